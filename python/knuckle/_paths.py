"""Where the package's data is (placeholder until the packaging branch lands)."""
import pathlib


def models_dir():
    here = pathlib.Path(__file__).resolve().parent / "models"
    if here.is_dir():
        return here
    src = pathlib.Path(__file__).resolve().parents[2] / "models"
    if src.is_dir():
        return src
    raise FileNotFoundError(f"knuckle: no models folder at {here}")
