"""Where the package's data is: the models (the scenarios, *.yaml, and the MJCF they name, *.xml).

They are the folder knuckle/models/ beside this file, in the package CMake builds
(build/python/knuckle/) and in the wheel setup.py builds alike. Pure Python: importable without
the compiled module.
"""
import pathlib as _pathlib


def models_dir():
    """The package's models folder, as a pathlib.Path: models_dir() / "pinch.yaml" is a scenario.

    A scenario names its MJCF relative to its own file, so the folder is used as it is. Raises
    FileNotFoundError if the package has no models folder (a package put together by hand, from
    python/knuckle/ alone).
    """
    d = _pathlib.Path(__file__).resolve().parent / "models"
    if not d.is_dir():
        raise FileNotFoundError(
            f"knuckle: the package has no models folder ({d}); the CMake build (build/python/knuckle/), "
            f"pip install . and the wheel put the repository's models/ there")
    return d
