from os import PathLike
from typing import Any, Iterator, KeysView, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, bytes, PathLike]
_Classes = Union[None, int, str, Sequence[Union[int, str]]]
_ClassNames = Union[None, Sequence[str], Mapping[int, str]]
_Splits = Union[None, _Path, Mapping[str, Union[str, Sequence[str]]]]
_Iou = Union[str, float, Sequence[float]]

class GroundTruthSet:
    @property
    def keys(self) -> list[str]: ...
    @property
    def ids(self) -> npt.NDArray[np.int64]: ...
    @property
    def sizes(self) -> npt.NDArray[np.int64]: ...
    path: str
    class_names: list[str]
    notes: list[str]
    def __len__(self) -> int: ...
    def num_boxes(self) -> int: ...
    def arrays(self) -> dict[str, Any]: ...

class PredictionSet:
    @property
    def num_read(self) -> int: ...
    @property
    def num_dropped_unknown(self) -> int: ...
    @property
    def class_names(self) -> list[str]: ...
    naming: str
    def __len__(self) -> int: ...
    def arrays(self) -> dict[str, Any]: ...

class Result:
    def __getitem__(self, split: str) -> dict[str, Any]: ...
    def __contains__(self, split: object) -> bool: ...
    def __iter__(self) -> Iterator[str]: ...
    def keys(self) -> KeysView[str]: ...
    @property
    def protocol(self) -> str: ...
    @property
    def options(self) -> dict[str, Any]: ...
    @property
    def warnings(self) -> list[str]: ...
    @property
    def notes(self) -> list[str]: ...
    def to_dict(self) -> dict[str, Any]: ...
    def curve(self, split: str = ..., iou: float = ...) -> dict[str, Any]: ...
    @property
    def per_image(self) -> dict[str, Any]: ...

def evaluate(
    gt: Any,
    predictions: Any,
    iou: _Iou = ...,
    protocol: str = ...,
    classes: _Classes = ...,
    per_class: bool = ...,
    cd_min_score: float = ...,
    splits: _Splits = ...,
    *,
    images: Union[None, int, Sequence[str]] = ...,
    class_names: _ClassNames = ...,
    max_dets: int = ...,
    coco_summary: bool = ...,
    drop_unknown: bool = ...,
    curves: bool = ...,
    full_curves: bool = ...,
    threads: int = ...,
    errors: bool = ...,
    errors_iou: Optional[float] = ...,
    background_iou: Optional[float] = ...,
    static: Optional[_Path] = ...,
) -> Result: ...
def score(
    gt_path: _Path,
    pred_path: _Path,
    iou: _Iou = ...,
    protocol: str = ...,
    classes: Union[None, str, Sequence[str]] = ...,
    per_class: bool = ...,
    cd_min_score: float = ...,
    splits: _Splits = ...,
    *,
    yolo_names: Optional[_Path] = ...,
    images_dir: Optional[_Path] = ...,
    pred_categories: Optional[str] = ...,
    max_dets: int = ...,
    coco_summary: bool = ...,
    drop_unknown: bool = ...,
    curves: bool = ...,
    full_curves: bool = ...,
    threads: int = ...,
    errors: bool = ...,
    errors_iou: Optional[float] = ...,
    background_iou: Optional[float] = ...,
    static: Optional[_Path] = ...,
) -> Result: ...
def read_ground_truth(
    path: _Path, *, yolo_names: Optional[_Path] = ..., images_dir: Optional[_Path] = ...
) -> GroundTruthSet: ...
def read_predictions(
    path: _Path, gt: GroundTruthSet, *, pred_categories: Optional[str] = ..., drop_unknown: bool = ...
) -> PredictionSet: ...

class Evaluator:
    def __init__(
        self,
        iou: _Iou = ...,
        protocol: str = ...,
        classes: _Classes = ...,
        per_class: bool = ...,
        cd_min_score: float = ...,
        splits: _Splits = ...,
        *,
        class_names: _ClassNames = ...,
        max_dets: int = ...,
        curves: bool = ...,
        full_curves: bool = ...,
    ) -> None: ...
    def __len__(self) -> int: ...
    def add(
        self,
        image_key: Union[str, int],
        gt_boxes: npt.ArrayLike,
        pred_boxes: npt.ArrayLike,
        scores: npt.ArrayLike,
        *,
        gt_labels: Optional[npt.ArrayLike] = ...,
        pred_labels: Optional[npt.ArrayLike] = ...,
        gt_iscrowd: Optional[npt.ArrayLike] = ...,
        gt_ignore: Optional[npt.ArrayLike] = ...,
        gt_area: Optional[npt.ArrayLike] = ...,
    ) -> None: ...
    def result(self) -> Result: ...

def heatmap_to_boxes(
    heatmap: npt.ArrayLike, image_size: Tuple[int, int], threshold: float = ..., min_area: int = ...
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def volume_heuristic(
    wav_path: _Path,
    times_s: npt.ArrayLike,
    *,
    window_s: float = ...,
    measure: str = ...,
    channels: Optional[Sequence[int]] = ...,
    positive_fraction: float = ...,
    negative_fraction: float = ...,
    snr_db: Optional[float] = ...,
    seed: int = ...,
    has_vehicle: Optional[npt.ArrayLike] = ...,
) -> dict[str, Any]: ...
