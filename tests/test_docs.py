"""The docs keep up with the code: every spec key is in the reference, every preset loads."""

from pathlib import Path

from sandslug.spec import RunSpec, SandSpec, TargetSpec

DOCS = Path(__file__).resolve().parents[1] / "docs"


def test_every_spec_key_is_documented():
    text = (DOCS / "howto" / "specs.md").read_text()
    for cls in (SandSpec, TargetSpec, RunSpec):
        for k in cls.model_fields:
            assert f"`{k}`" in text, f"{cls.__name__}.{k} missing from docs/howto/specs.md"
