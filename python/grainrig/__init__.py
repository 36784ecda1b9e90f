"""grainrig from Python: the bench analysers on numpy arrays, the material fit and query, and
scene runs — the same library code as the ``grainrig`` command line (after Darabi 2013).

Functions
---------
power(t, force, accel, ...)   FFT power flow (thesis eq 3-25), C_eq (eq 3-35), per tone
loop(t, force, disp, ...)     hysteresis loops: stiffness, loss factor (eq 5-18, 3-31, 5-9)
energy(t, columns, ...)       power as the slope of cumulative dissipated energy
fit(data, ...)                Prony series fitted to a DMTA master curve
query(model, T, f)            E', E'', η at temperature and frequency (the nomogram)
run(scene, ...)               a scene file or dict, as ``grainrig run --json``

Every result is a dict with the keys of the command line's ``--json`` output (units in the
names, uncertainties as ``<quantity>_uncertainty``); lists of numbers longer than one become
numpy arrays. Errors of the library (bad input, no tone found, ...) raise ``ValueError`` with
its message.
"""

from __future__ import annotations

import os
from typing import Any, Mapping

import numpy as np

from . import _native

__version__ = _native.__version__

__all__ = ["power", "loop", "energy", "fit", "query", "run", "__version__"]


def _arr(x: Any, name: str) -> np.ndarray:
    a = np.ascontiguousarray(x, dtype=np.float64)
    if a.ndim != 1:
        raise ValueError(f"{name} must be one-dimensional (got shape {a.shape})")
    return a


def _arrays(v: Any) -> Any:
    """Lists of numbers (longer than one) become float arrays; dicts and lists of dicts are
    walked."""
    if isinstance(v, dict):
        return {k: _arrays(x) for k, x in v.items()}
    if isinstance(v, list):
        if len(v) > 1 and all(
            isinstance(x, (int, float)) and not isinstance(x, bool) for x in v
        ):
            return np.asarray(v, dtype=np.float64)
        return [_arrays(x) for x in v]
    return v


def power(
    t,
    force,
    accel,
    *,
    motion_kind: str = "acceleration",
    frequencies_hz=None,
    window: str = "hann",
    segments: int = 8,
    skip_start_s: float = 0.0,
    welch: bool = False,
    time_tolerance: float = 0.01,
) -> dict:
    """Dissipated power by FFT power flow — ``grainrig analyse power``.

    Parameters
    ----------
    t : array_like, s
        Uniform sample times.
    force : array_like, N
        Force into the medium (positive into it).
    accel : array_like
        The motion channel: acceleration in m/s² by default; velocity (m/s) or displacement
        (m) with ``motion_kind="velocity"`` / ``"displacement"``.
    frequencies_hz : sequence of float, optional
        The excitation tones; default: detected (peaks of |F||V|, refined by phase tracking).
    window : str
        "hann" (default), "rect", "hamming", "blackman", "flattop", "kaiser:8.6", "tukey:0.25".
    segments : int
        Segments for the 95 % uncertainty (default 8).
    skip_start_s : float
        Start-up transient to skip, s.
    welch : bool
        Also the Welch cross-spectrum estimate (key ``welch``).

    Returns
    -------
    dict
        ``power_w``, ``power_w_uncertainty``, ``ceq_n_s_per_m``,
        ``ceq_n_s_per_m_uncertainty``, ``frequency_hz``, ``displacement_amplitude_m``,
        ``gamma``, ``tones`` (list of per-tone dicts with ``force_amplitude_n``,
        ``velocity_amplitude_m_s``, ``phase_force_minus_velocity_rad``, ``power_w``, ...),
        ``base_frequency_hz``, ``samples_used``, ``sample_rate_hz``, ``segments``,
        ``segment_power_w`` (array), ``notes``.

    Example
    -------
    >>> import numpy as np, grainrig
    >>> fs, f, c, X = 5000.0, 44.0, 12.0, 1e-3            # a pure dashpot
    >>> t = np.arange(int(fs * 0.5)) / fs
    >>> w = 2 * np.pi * f
    >>> x = X * np.sin(w * t)
    >>> r = grainrig.power(t, c * w * X * np.cos(w * t), -w**2 * x)
    >>> round(r["power_w"] / (0.5 * c * (w * X) ** 2), 6)   # eq 3-25 vs ½c(ωX)²
    1.0
    """
    fr = None if frequencies_hz is None else [float(f) for f in np.atleast_1d(frequencies_hz)]
    return _arrays(
        _native.power(
            _arr(t, "t"),
            _arr(force, "force"),
            _arr(accel, "accel"),
            motion_kind=motion_kind,
            frequencies_hz=fr,
            window=window,
            segments=int(segments),
            skip_start_s=float(skip_start_s),
            welch=bool(welch),
            time_tolerance=float(time_tolerance),
        )
    )


def loop(
    t,
    force,
    disp=None,
    *,
    accel=None,
    vel=None,
    bias_stiffness_n_per_m: float = 0.0,
    moving_mass_kg: float = 0.0,
    particles: int = 1,
    loss_offset: float = 0.0,
    frequency_hz: float | None = None,
    skip_cycles: int = 0,
    displacement_from: str = "disp",
    integration_band_hz=None,
    time_tolerance: float = 0.01,
) -> dict:
    """Hysteresis loops: dynamic stiffness, loss factor, energy per cycle —
    ``grainrig analyse loop``.

    The specimen force is eq 5-18, ``F = F_ft − k_bs·x − m_p·ẍ``; the loss factor
    η = W/(2πU_max) − offset (eq 3-31); the Hertz-average stiffness per particle ⅔·k/n
    (eq 5-9).

    Parameters
    ----------
    t : array_like, s
    force : array_like, N — force-transducer reading.
    disp : array_like, m, optional — displacement; without it set ``displacement_from`` to
        "accel" or "vel" and pass that channel (integrated in the frequency domain).
    accel : array_like, m/s², optional — needed with ``moving_mass_kg`` > 0.
    vel : array_like, m/s, optional.
    bias_stiffness_n_per_m, moving_mass_kg : float — rig constants (thesis rig: 19 770 N/m,
        0.070 kg).
    particles : int — specimens in parallel (thesis: 3).
    loss_offset : float — subtracted from every η (thesis: 0.034).
    frequency_hz : float, optional — excitation frequency (default: detected).
    skip_cycles : int — cycles discarded at the start.
    integration_band_hz : (low, high), optional — integration band (default [f₀/2, fs/2]).

    Returns
    -------
    dict
        ``frequency_hz``, ``cycles``, ``stiffness_n_per_m`` and ``loss_factor`` (dicts of
        ``min``, ``mean``, ``max``, ``uncertainty``), ``energy_per_cycle_j``, ``power_w``,
        ``displacement_amplitude_m``, ``force_amplitude_n``, ``per_cycle`` (list of dicts).
    """
    opt = {k: _arr(v, k) for k, v in (("accel", accel), ("vel", vel)) if v is not None}
    return _arrays(
        _native.loop(
            _arr(t, "t"),
            _arr(force, "force"),
            None if disp is None else _arr(disp, "disp"),
            bias_stiffness_n_per_m=float(bias_stiffness_n_per_m),
            moving_mass_kg=float(moving_mass_kg),
            particles=int(particles),
            loss_offset=float(loss_offset),
            frequency_hz=None if frequency_hz is None else float(frequency_hz),
            skip_cycles=int(skip_cycles),
            displacement_from=displacement_from,
            integration_band_hz=None
            if integration_band_hz is None
            else tuple(float(x) for x in integration_band_hz),
            time_tolerance=float(time_tolerance),
            **opt,
        )
    )


def energy(
    t,
    columns: Mapping[str, Any],
    total=None,
    *,
    frequency_hz: float | None = None,
    blocks: int = 20,
    tolerance: float = 0.05,
    transient_end_s: float | None = None,
    time_tolerance: float = 0.01,
) -> dict:
    """Steady dissipated power as the slope of cumulative energy after the transient —
    ``grainrig analyse energy``.

    Parameters
    ----------
    t : array_like, s
    columns : mapping of name → array_like, J
        Cumulative dissipated energy per mechanism, e.g.
        ``{"dissipated_friction_j": ef, "dissipated_viscous_j": ev}``.
    total : array_like, J, optional — the total (default: the sum of the columns).
    frequency_hz : float, optional — blocks become whole periods (recommended).
    blocks : int — number of blocks (default 20, at least 4).
    tolerance : float — relative tolerance of block slopes for the steady state.
    transient_end_s : float, optional — force the end of the transient.

    Returns
    -------
    dict
        ``transient_end_s``, ``fit_start_s``, ``fit_end_s``, ``blocks_used``, ``total`` and
        ``columns`` (each ``name``, ``power_w``, ``power_w_uncertainty``), ``notes``.
    """
    cols = [(str(k), _arr(v, str(k))) for k, v in columns.items()]
    return _arrays(
        _native.energy(
            _arr(t, "t"),
            cols,
            None if total is None else _arr(total, "total"),
            frequency_hz=None if frequency_hz is None else float(frequency_hz),
            blocks=int(blocks),
            tolerance=float(tolerance),
            transient_end_s=None if transient_end_s is None else float(transient_end_s),
            time_tolerance=float(time_tolerance),
        )
    )


def fit(
    data,
    *,
    reference_c: float = 20.0,
    terms: int = 20,
    auto: bool = False,
    target_log_storage: float = 0.04,
    target_tan_delta: float = 0.07,
    max_terms: int = 40,
    shift: str = "fitted",
    c1: float = 8.99,
    c2: float = 97.30,
    t0_c: float = -30.0,
    tau_range_s=None,
) -> dict:
    """Fit a Prony series to the master curve of DMTA data — ``grainrig material fit``
    (thesis chapter 3: time–temperature superposition, eq 3-16 to 3-18; Prony series).

    Parameters
    ----------
    data : str | os.PathLike | mapping
        A DMTA file (this crate's columns or an instrument's export, as ``--data``), or a
        mapping of arrays ``temperature_c``, ``frequency_hz``, ``storage_modulus_pa``,
        ``tan_delta``.
    reference_c : float — reference temperature, °C (default 20).
    terms : int — number of Prony terms (default 20); ``auto=True`` chooses the fewest
        meeting ``target_log_storage`` (decades) and ``target_tan_delta`` up to ``max_terms``.
    shift : "fitted" | "fitted-wlf" | "given-wlf"
    c1, c2, t0_c : float — the given WLF constants (C2 in K, T0 in °C).
    tau_range_s : (min, max), optional — shortest and longest relaxation time, s.

    Returns
    -------
    dict
        ``model`` (for :func:`query`; ``json.dump`` it to use with
        ``grainrig material query --model``), ``fit`` (``terms``, ``series``, ``errors``
        with ``rms_log10_storage`` and ``rms_tan_delta``), ``analysis`` (artefacts, shift
        factors, WLF fit, collapse quality), ``auto`` (every N tried, with ``auto=True``).
    """
    if isinstance(data, Mapping):
        data = {k: [float(x) for x in np.atleast_1d(v)] for k, v in data.items()}
    else:
        data = os.fspath(data)
    return _arrays(
        _native.fit(
            data,
            reference_c=float(reference_c),
            terms=int(terms),
            auto=bool(auto),
            target_log_storage=float(target_log_storage),
            target_tan_delta=float(target_tan_delta),
            max_terms=int(max_terms),
            shift=shift,
            c1=float(c1),
            c2=float(c2),
            t0_c=float(t0_c),
            tau_range_s=None if tau_range_s is None else tuple(float(x) for x in tau_range_s),
        )
    )


def _plain(v: Any) -> Any:
    """numpy arrays back to lists (a model dict from :func:`fit` goes back to the library)."""
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, np.generic):
        return v.item()
    return v


_QUERY_KEYS = (
    "storage_modulus_pa",
    "loss_modulus_pa",
    "loss_factor",
    "reduced_frequency_hz",
    "log10_shift",
    "extrapolated",
)


def query(model, temperature_c, frequency_hz) -> dict:
    """Storage modulus E', loss modulus E'' and loss factor η at a temperature and frequency
    — ``grainrig material query`` (the reduced frequency of eq 3-18 in the Prony series).

    Parameters
    ----------
    model : mapping | str | os.PathLike
        ``fit(...)["model"]``, or a model file saved by ``grainrig material fit --out``.
    temperature_c : float or array_like, °C
    frequency_hz : float or array_like, Hz (broadcast against ``temperature_c``)

    Returns
    -------
    dict
        ``storage_modulus_pa``, ``loss_modulus_pa``, ``loss_factor``,
        ``reduced_frequency_hz``, ``log10_shift``, ``extrapolated``: scalars for scalar
        input, arrays (of the broadcast shape) otherwise.
    """
    m = _plain(dict(model)) if isinstance(model, Mapping) else os.fspath(model)
    tc, fr = np.broadcast_arrays(
        np.asarray(temperature_c, dtype=np.float64), np.asarray(frequency_hz, dtype=np.float64)
    )
    pts = _native.query_points(m, tc.ravel().tolist(), fr.ravel().tolist())
    if tc.ndim == 0:
        return pts[0]
    out = {}
    for k in _QUERY_KEYS:
        dtype = bool if k == "extrapolated" else np.float64
        out[k] = np.array([p[k] for p in pts], dtype=dtype).reshape(tc.shape)
    return out


def run(
    scene,
    *,
    set: Mapping[str, Any] | None = None,
    out_dir=None,
    plot_dir=None,
    halve_dt: bool = False,
    base_dir=None,
) -> dict:
    """Run a virtual experiment — ``grainrig run SCENE --json``.

    Parameters
    ----------
    scene : str | os.PathLike | mapping
        A scene file (``rigs/*.toml``), or its content as a mapping (nested dicts for the
        TOML tables; its relative paths are taken from ``base_dir``, default the working
        directory).
    set : mapping, optional
        Overrides as ``--set`` does: ``{"shaking.frequency_hz": 90, "packing.seed": 2}``.
    out_dir, plot_dir : path, optional
        Where traces/output files and figures go (default: nowhere, or the scene's own
        output directory).
    halve_dt : bool
        Also run at half the time step and report the difference.

    Returns
    -------
    dict
        The typed result of the scene's kind with a ``kind`` key: the object
        ``grainrig run --json`` prints (e.g. a container scene: ``points``, each with
        ``power_w``, ``power_w_uncertainty``, ``gamma``, ...; ``files_written`` when files
        were written).
    """
    if isinstance(scene, Mapping):
        scene = _plain(dict(scene))
    else:
        scene = os.fspath(scene)
    return _arrays(
        _native.run(
            scene,
            set=None if set is None else [(str(k), _plain(v)) for k, v in set.items()],
            out_dir=None if out_dir is None else os.fspath(out_dir),
            plot_dir=None if plot_dir is None else os.fspath(plot_dir),
            halve_dt=bool(halve_dt),
            base_dir=None if base_dir is None else os.fspath(base_dir),
        )
    )
