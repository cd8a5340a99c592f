"""snaprom: data-driven LPV reduced-order models (DMDc/aDMDc, IOROM, BMD) from simulator data.

Python bindings of the snaprom C++ library (see python/README.md). Arrays are NumPy float64,
time-major (T, n) like the dataset files; matrices have their natural shape.
"""
from ._snaprom import (  # noqa: F401  (re-exported)
    Dataset,
    Error,
    FileError,
    InputError,
    Model,
    NumericalError,
    OptionError,
    SnapromWarning,
    StandardForm,
    __version__,
    compare,
    load_dataset,
    load_model,
)
from . import _snaprom
from . import plant  # noqa: F401

__all__ = [
    "Dataset", "Model", "StandardForm", "load_dataset", "load_model", "fit", "compare", "reduce", "plant",
    "Error", "InputError", "FileError", "OptionError", "NumericalError", "SnapromWarning",
]


def fit(dataset, method="bmd", order=10, *, orders=None, algebraic=None, gramian="automatic",
        gramian_order=40, hsv_weighting=False, hsv_threshold=0.0, test_space_rcond=1e-10,
        regression_rtol=-1.0, basis="stacked", truncation_rule="order_plus_offset", truncation=0,
        truncation_offset=10, gd_beta=1.0, interpolation="linear", out_of_grid="error",
        role="training", out_of_core=False, memory_limit=None, chunk_columns=0, progress=None):
    """Fit a reduced model to a dataset's training runs, as `snaprom fit` does.

    dataset: a snaprom.Dataset or a dataset file path (a path is needed for out_of_core/memory_limit).
    method: 'dmdc', 'admdc' (banks: simulated as banks, never interpolated), 'iorom', 'bmd'.
    order: n_z (library default 10; bmd 0 = from hsv_threshold; admdc 0 = Gavish-Donoho).
    orders: a list of orders or 'A:B' / 'A:STEP:B' / 'N,M,...' - returns one Model per order, sharing the
        factorizations (the sweep form of `snaprom fit --orders`).
    algebraic: the L, P terms (None: on, except for dmdc).
    bmd: gramian ('automatic', 'runs', 'identified', 'model'), gramian_order (identified-model
        Gramians, 40), hsv_weighting (seed 002 eq. 25), hsv_threshold, test_space_rcond.
    iorom: basis ('stacked', 'incremental'). iorom/bmd/dmdc: regression_rtol (< 0: MATLAB pinv).
    admdc/dmdc: truncation_rule ('order_plus_offset', 'fixed', 'gavish_donoho', 'at_least_fixed'),
        truncation, truncation_offset (10), gd_beta (1).
    Stored in the model: interpolation ('linear', 'monotone_cubic'), out_of_grid ('error', 'clamp',
        'extrapolate'). role: the runs used for training.
    iorom/bmd: out_of_core=True streams the runs from the file; memory_limit (bytes or '200M') streams
        when the in-memory fit would exceed it; chunk_columns.
    progress: optional callable(stage, done, total). The GIL is released while fitting.
    Warnings of the fit are emitted as snaprom.SnapromWarning and kept in Model.diagnostics.
    """
    if isinstance(orders, str):
        orders = _parse_orders(orders)
    models, sweep = _snaprom._fit(dataset, method, int(order), orders, algebraic, gramian, int(gramian_order),
                                  bool(hsv_weighting), float(hsv_threshold), float(test_space_rcond),
                                  float(regression_rtol), basis, truncation_rule, int(truncation),
                                  int(truncation_offset), float(gd_beta), interpolation, out_of_grid, role,
                                  bool(out_of_core), memory_limit, int(chunk_columns), progress)
    return list(models) if sweep else models[0]


def _parse_orders(spec):
    """The order grammar of `snaprom fit --orders`: N, A:B, A:STEP:B (MATLAB) or lists of these."""
    return _snaprom.parse_orders(spec)


def reduce(dataset, method="oblique", order=0, *, epsilon=1e-6, hsv_weighting=True, input_filter=None,
           output_filter=None, band=None, keep=(), tol=0.1, residualize=False):
    """Model-based reduction of the gridded LPV model in a dataset's points/*/model groups, as
    `snaprom reduce` does (mor/oblique_projection.h, mor/modal_matching.h).

    method 'oblique': parameter-varying oblique projection (seed 002); order n_z (0: by epsilon),
        hsv_weighting (eq. 25), input_filter / output_filter = (order, cutoff_rad_s) Butterworth weights.
    method 'modal': modal matching (seed 000); band = (lo, hi) rad/s or keep = subset indices, tol,
        residualize; order > 0 adds balanced truncation after the matching.
    Returns a Model (an LPV model; save it with Model.save).
    """
    return _snaprom._reduce(dataset, method, int(order), float(epsilon), bool(hsv_weighting), input_filter,
                            output_filter, band, [int(k) for k in keep], float(tol), bool(residualize))
