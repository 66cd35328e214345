"""``mvrank.check``: a dataset's check as typed, frozen records, on a COLMAP model in memory or on disk.

:func:`check` runs the check of :mod:`numeric.measured.track_check` (``test="track"``) or the test of one
observation of :mod:`numeric.measured.observation_check` (``test="observation"``, the default here) on a
``pycolmap.Reconstruction``, a dataset folder (COLMAP model or VGG layout) or a
:class:`~numeric.measured.dataset.Dataset`, and returns a :class:`CheckResult`: its tracks (:class:`TrackResult`,
each with its :class:`Observation` records under the test of one observation), a summary per image
(:class:`ImageSummary`), per kind (:class:`KindSummary`) and the noise model; ``to_json()`` is the document
``mvrank check --json`` writes. Nothing is written to disk.

>>> from numeric.measured import synthetic_colmap as sc
>>> from numeric.measured.colmap_model import write_colmap
>>> import tempfile, pycolmap
>>> ds, planted = sc.scene("SIMPLE_RADIAL", m=5, n=120, sigma_px=0.5, mismatches=3, seed=4)
>>> with tempfile.TemporaryDirectory() as d:
...     write_colmap(ds, d, binary=True)
...     reconstruction = pycolmap.Reconstruction(d)
>>> from mvrank import check
>>> result = check(reconstruction)
>>> result.points.tracks, result.points.tested
(120, 120)
>>> flagged = {t.row: t for t in result.tracks if not t.consistent}
>>> set(planted) <= set(flagged), len(flagged)        # the 3 planted, and one false alarm (at 1 %)
(True, 4)
>>> t = flagged[8]
>>> t.suspect_view == planted[8], t.p < 1e-12, t.observations[0].image_id >= 1
(True, True, True)
>>> round(result.noise_model["sigma_px"], 1)
0.5
>>> sorted(result.to_json())[:3]
['false_alarm', 'images', 'notes']
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

from numeric.base.collector import paused
from numeric.measured.dataset import Dataset
from numeric.measured.observation_check import OBSERVATION_FIELDS
from numeric.measured.track_check import DEFAULT_FALSE_ALARM

TESTS = ("observation", "track")


@dataclass(frozen=True)
class Observation:
    """One observation of a track: its image, COLMAP's IMAGE_ID and POINT2D_IDX (``-1`` and the corner's or
    segment's index for another layout), its residual (px: a point's reprojection error at the fit of the rank
    condition, a segment's end-point correction), its w-test statistic (units of ``sigma^2``), degrees of freedom
    and p-value."""
    image: str
    image_id: int
    point2D_idx: int
    residual_px: float
    w: float
    dof: int
    p: float


@dataclass(frozen=True)
class TrackResult:
    """One track: ``kind`` (point, line), ``id`` (COLMAP: POINT3D_ID; VGG: the match file's row), ``views``
    (0-based) and ``images``, ``score`` (larger = more suspicious: ``-log10 p`` under the test of one observation,
    the RMS pixel residual under the whole-track test), ``p`` (None under the whole-track test), ``chi2`` and
    ``dof`` (the whole track's statistic in units of ``sigma^2``), ``consistent``, the suspect view and image and
    whether the track is consistent without it, and its observations (empty under the whole-track test)."""
    kind: str
    id: int
    row: int
    views: tuple
    images: tuple
    score: float | None
    p: float | None
    chi2: float | None
    dof: int
    consistent: bool
    suspect_view: int | None
    suspect_image: str | None
    consistent_without_suspect: bool | None
    observations: tuple = ()


@dataclass(frozen=True)
class ImageSummary:
    """One image: its view, name, the observations of tested point tracks in it, how many of those tracks are
    flagged, how often it is a suspect, and its noise level (px)."""
    view: int
    image: str
    observations: int
    flagged: int
    suspect: int
    sigma_px: float | None


@dataclass(frozen=True)
class KindSummary:
    """The tracks of one kind: how many, tested, flagged, untested, the noise level (px) and where it came from,
    and the test that decided them."""
    tracks: int
    tested: int
    flagged: int
    untested: int
    sigma_px: float | None
    sigma_source: str
    test: str


@dataclass(frozen=True)
class CheckResult:
    """A dataset's check (module docstring). ``noise_model`` is the one the test of one observation used for the
    point tracks (None under the whole-track test), ``line_noise_model`` the line tracks' (None without line
    tracks to test): ``mvrank check --noise-from`` and :func:`check`'s ``noise_from`` and ``line_noise_from`` take
    them back.
    ``tracks`` and ``images`` are built from the result on first use."""
    dataset: str
    test: str
    false_alarm: float
    points: KindSummary
    lines: KindSummary
    notes: tuple
    noise_model: dict | None
    seconds: float
    document: dict = field(repr=False, compare=False)
    line_noise_model: dict | None = None

    @cached_property
    def tracks(self) -> tuple:
        """Every tested track, a :class:`TrackResult` each."""
        return tuple(_track(t) for t in self.document["tracks"])

    @cached_property
    def images(self) -> tuple:
        """Every image, an :class:`ImageSummary` each."""
        return tuple(ImageSummary(i["view"], i["image"], i["observations"], i["flagged"], i["suspect"],
                                  i["sigma_px"]) for i in self.document["images"])

    @property
    def duplicates(self) -> tuple:
        """A COLMAP model's points observed twice in one image: which observation was kept (nearest the model's
        reprojection) and which dropped, each a dictionary (:func:`json_document`)."""
        return tuple(self.document.get("duplicates", ()))

    def to_json(self) -> dict:
        """The document ``mvrank check --json`` writes for this dataset (:func:`json_document`)."""
        return json_document(self.document)


TRACK_KEYS = ("kind", "id", "row", "views", "images", "score", "p", "chi2", "dof", "consistent", "suspect_view",
              "suspect_image", "consistent_without_suspect") + OBSERVATION_FIELDS


def json_document(res: dict) -> dict:
    """A check's result dictionary as ``mvrank check --json`` writes it: the summary, false-alarm rate, notes,
    images and each track's ``TRACK_KEYS`` that it has (and the test, when it is the test of one observation; a
    COLMAP model's points observed twice in one image, ``duplicates``: which observation was kept, by its distance
    to the model's reprojection)."""
    doc = {"summary": res["summary"], "false_alarm": res["false_alarm"], "notes": res["notes"],
           "images": res["images"], "tracks": [{k: t[k] for k in TRACK_KEYS if k in t} for t in res["tracks"]]}
    if res.get("test") == "observation":
        doc["test"] = "observation"
    if res.get("duplicates"):
        doc["duplicates"] = res["duplicates"]
    if "filtered" in res:
        doc["filtered"] = res["filtered"]
    return doc


def _kind(summary: dict, test: str) -> KindSummary:
    return KindSummary(summary["tracks"], summary["tested"], summary["flagged"], summary["untested"],
                       summary["sigma_px"], summary["sigma_source"], summary.get("test", test))


def _track(t: dict) -> TrackResult:
    obs = ()
    if "image_ids" in t:
        obs = tuple(Observation(im, *vals) for im, *vals in zip(t["images"], *(t[f] for f in OBSERVATION_FIELDS)))
    return TrackResult(t["kind"], t["id"], t["row"], tuple(t["views"]), tuple(t["images"]), t["score"], t.get("p"),
                       t["chi2"], t["dof"], t["consistent"], t["suspect_view"], t["suspect_image"],
                       t["consistent_without_suspect"], obs)


def result_of(res: dict) -> CheckResult:
    """The typed record of a check's result dictionary (:func:`numeric.measured.track_check.check_dataset`)."""
    test = res.get("test", "track")
    s = res["summary"]
    return CheckResult(res["dataset"], test, res["false_alarm"], _kind(s["points"], test), _kind(s["lines"], "track"),
                       tuple(res["notes"]), s["points"].get("noise_model"), s["seconds"], res,
                       s["lines"].get("noise_model"))


def dataset_of(source, name: str | None = None) -> Dataset:
    """A :class:`~numeric.measured.dataset.Dataset` from a ``pycolmap.Reconstruction``, a dataset folder or a
    Dataset (``DatasetError`` for one that cannot be read)."""
    if isinstance(source, Dataset):
        return source
    if isinstance(source, (str, Path)):
        from numeric.measured.readers import read_dataset
        return read_dataset(Path(source))
    from numeric.measured.colmap_model import from_reconstruction
    return from_reconstruction(source, name or "reconstruction")


def check(source, test: str = "observation", false_alarm: float = DEFAULT_FALSE_ALARM,
          sigma_px: float | None = None, noise_from: dict | None = None, noise: str = "uniform",
          line_noise_from: dict | None = None) -> CheckResult:
    """Check every track of ``source`` (a ``pycolmap.Reconstruction``, a dataset folder or a Dataset) against
    the rank conditions: ``test="observation"`` the test of one observation, ``"track"`` the whole-track test;
    ``false_alarm`` per track; ``sigma_px`` a noise level to use instead of the one estimated; ``noise_from`` an
    earlier result's ``noise_model`` (the test of one observation; ``line_noise_from`` its
    ``line_noise_model``); ``noise`` the whole-track test's noise model
    (``"uniform"``, ``"image"``: :mod:`numeric.measured.noise_model`). Returns a :class:`CheckResult`."""
    if test not in TESTS:
        raise ValueError(f"test {test!r}: one of {', '.join(TESTS)}")
    if not 0 < false_alarm < 1:
        raise ValueError(f"false_alarm is a probability in (0, 1) (got {false_alarm})")
    if (noise_from is not None or line_noise_from is not None) and test != "observation":
        raise ValueError("noise_from is the noise model of the test of one observation: give test='observation'")
    ds = dataset_of(source)
    with paused():                       # about 10 containers per track, none in a cycle
        if test == "observation":
            from numeric.measured.observation_check import check as by_observation
            return result_of(by_observation(ds, false_alarm, noise_from, sigma_px, noise, line_noise_from))
        from numeric.measured.track_check import check_dataset
        return result_of(check_dataset(ds, sigma_px, false_alarm, noise))
