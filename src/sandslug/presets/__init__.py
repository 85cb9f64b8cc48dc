"""The shipped presets (``*.toml`` here); their names, in the order messages list them, without
importing the spec (the CLI's help needs them at once)."""

from importlib import resources

# the shipped presets in the order messages list them; any other presets/*.toml follows
_PRESET_ORDER = ("rigid", "block", "block-pulse", "plate-pulse", "G-I", "G-II", "G-III", "G-IV")
_PRESET_FILES = sorted(f.name[:-5] for f in resources.files(__name__).iterdir()
                       if f.name.endswith(".toml"))
PRESET_NAMES = (tuple(n for n in _PRESET_ORDER if n in _PRESET_FILES)
                + tuple(n for n in _PRESET_FILES if n not in _PRESET_ORDER))
