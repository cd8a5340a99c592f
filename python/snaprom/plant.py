"""The built-in plants (solvers/dataset_generator.h): `snaprom plant generate` / `export-linear`."""
import json

from . import _snaprom


def generate(config=None, *, progress=None, output=None, full=False):
    """Generate a dataset of the built-in plant.

    config: a dict with the keys of DatasetGeneratorOptions (the JSON of `snaprom plant generate
        --config`, e.g. datasets/standard/typical_section.json), or a path to such a JSON file;
        None: the seed 003 standard wing set. Unknown keys raise snaprom.OptionError.
    output: also write the dataset file there.
    full: return (dataset, point_diagnostics, summary) instead of the dataset alone.
    """
    if config is None:
        config = {}
    elif not isinstance(config, dict):
        with open(config, encoding="utf-8") as f:
            config = json.load(f)
    config = {k: v for k, v in config.items() if k != "output"}  # as the CLI
    dataset, points, summary = _snaprom._plant_generate(json.dumps(config), progress)
    if output is not None:
        dataset.save(str(output))
    return (dataset, points, summary) if full else dataset


def export_linear(dataset, *, progress=None):
    """Add the exact linear operators per grid point (points/<id>/model) to a generated dataset,
    in place (what `snaprom reduce` and BMD's model Gramians use)."""
    _snaprom._plant_export_linear(dataset, progress)
    return dataset
