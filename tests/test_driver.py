"""The shared time loop: sampling schedule, checkpoint/resume bit-for-bit, signals, blow-ups."""

import os
import signal

import numpy as np
import pytest

from sandslug.driver import CHECKPOINT, Interrupted, drive, resume_state
from sandslug.errors import BlowUpError
from sandslug.result import Frame


class Oscillator:
    """x'' = −x by leapfrog: an exact invariant to check, cheap state to checkpoint."""

    def __init__(self, dt=1e-3, blow_at=None, kill_at=None):
        self.t, self.n_steps, self.dt = 0.0, 0, dt
        self.x = np.array([1.0])
        self.v = np.array([0.0])
        self.blow_at, self.kill_at = blow_at, kill_at

    def advance(self, n_max, t_stop):
        n = min(n_max, int(np.ceil((t_stop - self.t) / self.dt - 1e-9)))
        for _ in range(max(n, 0)):
            self.v -= 0.5 * self.dt * self.x
            self.x += self.dt * self.v
            self.v -= 0.5 * self.dt * self.x
            self.n_steps += 1
            self.t = self.n_steps * self.dt
            if self.blow_at is not None and self.n_steps >= self.blow_at:
                self.x[0] = np.nan
            if self.kill_at is not None and self.n_steps == self.kill_at:
                os.kill(os.getpid(), signal.SIGTERM)

    def sample(self):
        return {"t": self.t, "x": self.x[0], "v": self.v[0]}

    def state(self):
        return {"x": self.x, "v": self.v, "n": np.array([self.n_steps])}

    def restore(self, st):
        self.x, self.v = st["x"].copy(), st["v"].copy()
        self.n_steps = int(st["n"][0])
        self.t = self.n_steps * self.dt

    def finished(self):
        return False

    def check(self):
        if not np.isfinite(self.x).all():
            raise BlowUpError(f"x is NaN at t = {self.t}")

    def frame(self):
        return Frame(t=self.t)

    def info(self):
        return {"dt": self.dt}


def test_samples_on_a_fixed_schedule_and_physics():
    r = drive(Oscillator(), t_end=2 * np.pi, sample_dt=0.1)
    t = r.history["t"]
    assert t[0] == 0 and np.allclose(np.diff(t)[:-1], 0.1)
    assert np.allclose(r.history["x"], np.cos(t), atol=1e-6)


def test_checkpoint_resume_is_bit_for_bit(tmp_path):
    ref = drive(Oscillator(), t_end=3.0, sample_dt=0.07)
    with pytest.raises(Interrupted):
        drive(Oscillator(kill_at=1234), t_end=3.0, sample_dt=0.07, checkpoint_dir=tmp_path,
              checkpoint_every=500)
    st, hist, meta = resume_state(tmp_path / CHECKPOINT)
    assert meta["n_steps"] >= 1234
    o = Oscillator()
    o.restore(st)
    res = drive(o, t_end=3.0, sample_dt=0.07, history=hist)
    for k in ref.history:
        assert np.array_equal(ref.history[k], res.history[k]), k


def test_blow_up_keeps_history():
    with pytest.raises(BlowUpError) as ei:
        drive(Oscillator(blow_at=450), t_end=1.0, sample_dt=0.1)
    assert len(ei.value.history["t"]) == 5  # samples at steps 0, 100, …, 400


def test_frames_evenly_spaced():
    got = []
    drive(Oscillator(), t_end=1.0, sample_dt=0.1, n_frames=5,
          frame_sink=lambda fr, k: got.append((k, round(fr.t, 6))))
    assert got == [(0, 0.0), (1, 0.25), (2, 0.5), (3, 0.75), (4, 1.0)]
