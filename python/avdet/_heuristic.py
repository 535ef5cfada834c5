"""The volume heuristic over a recording (the teacher's labels)."""

import numpy as _np

from . import _avdet
from ._inputs import _check_readable


def volume_heuristic(
    wav_path,
    times_s,
    *,
    window_s=1.0,
    measure="rms",
    channels=None,
    positive_fraction=0.15,
    negative_fraction=0.15,
    snr_db=None,
    seed=0,
    has_vehicle=None,
):
    """The paper's volume heuristic over one recording (Sec. III-B).

    For each time in `times_s` (seconds from the recording's start, e.g. the
    image timestamps), the volume V of the window of `window_s` seconds
    centred on it (per channel RMS, mean absolute value or peak, averaged over
    `channels`, default all), divided by the recording's maximum magnitude V0;
    the loudest `positive_fraction` of the images are "positive", the quietest
    `negative_fraction` "negative", the rest "inconclusive". snr_db adds white
    Gaussian noise at that SNR per channel (``avdet noise``'s definition),
    seeded by `seed`. With has_vehicle (one bool per time) the precision of
    the labels is measured as ``avdet heuristic`` does.
    Returns a dict: volume, ratio (arrays), max_magnitude, labels,
    positive_threshold, negative_threshold, sample_rate, channels, [precision].
    """
    path = _check_readable(wav_path, "audio")
    times = [float(t) for t in _np.asarray(times_s, dtype=_np.float64).reshape(-1)]
    hv = None if has_vehicle is None else [bool(v) for v in _np.asarray(has_vehicle).reshape(-1)]
    return _avdet.volume_heuristic(
        path, times, float(window_s), str(measure), [] if channels is None else [int(c) for c in channels],
        float(positive_fraction), float(negative_fraction), None if snr_db is None else float(snr_db), int(seed), hv,
    )


# Public as avdet.<name> (reprs, pickles and help name the package).
for _public in (volume_heuristic,):
    _public.__module__ = "avdet"
del _public
