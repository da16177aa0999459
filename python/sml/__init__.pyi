# SPDX-License-Identifier: GPL-3.0-or-later
# Type stubs of the sml module (editors complete from them); the docstrings of
# the compiled module (help(sml.label)) and doc/python.md say the same.
# Defaults written `...` are the library's (sml.default_options()).
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import os

import numpy as np
import numpy.typing as npt

__all__: List[str]

class InputError(ValueError):
    """Bad input: names the file, array or field, and what was expected."""

class OutputError(OSError):
    """An output could not be written."""

class Camera:
    # COLMAP's model name: SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, OPENCV_FISHEYE,
    # FULL_OPENCV, FOV, SIMPLE_RADIAL_FISHEYE, RADIAL_FISHEYE or THIN_PRISM_FISHEYE; params in COLMAP's order.
    model: str
    id: int
    width: int
    height: int
    params: List[float]
    def __init__(self, model: str, width: int, height: int, params: Sequence[float], id: int = 0) -> None: ...
    def scaled_to(self, width: int, height: int) -> Camera: ...

class Pose:
    R: npt.NDArray[np.float64]
    t: npt.NDArray[np.float64]
    def __init__(self, R: npt.ArrayLike, t: npt.ArrayLike) -> None: ...
    @staticmethod
    def from_colmap(qvec: Sequence[float], tvec: Sequence[float]) -> Pose: ...
    @property
    def center(self) -> npt.NDArray[np.float64]: ...

class View:
    image_id: int
    name: str
    stem: str
    camera: Camera
    pose: Pose
    likelihood_path: str
    gt_path: str
    def __init__(self, camera: Camera, pose: Pose, name: str = "") -> None: ...

class ClassInfo:
    index: int
    name: str
    rgb: Tuple[int, int, int]
    orientation: Optional[str]
    def __init__(self, name: str, rgb: Tuple[int, int, int] = (0, 0, 0), orientation: Optional[str] = None) -> None: ...

class Scene:
    @property
    def vertices(self) -> npt.NDArray[np.float64]: ...
    @property
    def faces(self) -> npt.NDArray[np.int32]: ...
    classes: List[ClassInfo]
    views: List[View]
    @property
    def origin(self) -> npt.NDArray[np.float64]: ...
    @property
    def gt_faces(self) -> Optional[npt.NDArray[np.int32]]: ...
    @property
    def root(self) -> str: ...
    @property
    def mesh_path(self) -> str: ...
    @property
    def num_faces(self) -> int: ...

class Result:
    @property
    def labels(self) -> npt.NDArray[np.int32]: ...
    @property
    def posteriors(self) -> npt.NDArray[np.float32]: ...
    @property
    def energy(self) -> float: ...
    @property
    def view_count(self) -> Optional[npt.NDArray[np.uint32]]: ...
    @property
    def visible_area(self) -> Optional[npt.NDArray[np.float32]]: ...
    @property
    def vertex_labels(self) -> Optional[npt.NDArray[np.int32]]: ...
    @property
    def report(self) -> Dict[str, Any]: ...

ViewLike = Union[View, Dict[str, Any]]
ClassLike = Union[ClassInfo, str, Dict[str, Any]]
Likelihoods = Union[None, Sequence[Optional[npt.ArrayLike]], Callable[[int], Optional[npt.ArrayLike]]]
Progress = Union[None, bool, Callable[[str, int, int], Any]]

def read_scene(path: str, *, cameras: Optional[str] = None, classes: Optional[str] = None,
               require_likelihoods: bool = True, read_ground_truth: bool = True) -> Scene: ...

def label(vertices: npt.ArrayLike, faces: npt.ArrayLike, views: Sequence[ViewLike], classes: Sequence[ClassLike], *,
          likelihoods: Likelihoods = None, ground_truth: Optional[npt.ArrayLike] = None,
          fixed_labels: Union[None, npt.ArrayLike, str, os.PathLike] = None,
          method: str = ..., prior: str = ..., mu1: Optional[float] = None, mu2: Optional[float] = None,
          mu3: Optional[float] = None, coarse_smoothness: float = ..., data_epsilon: float = ...,
          cell_size: Optional[float] = None, cell_fraction: float = ..., azimuth_bins: int = ...,
          inclination_bins: int = ..., normalization: str = ..., frequency_weight: float = ...,
          orientation_weight: float = ..., prior_rounds: int = ..., prior_rounds_settle: float = ...,
          histograms_from: str = ...,
          orientation: Optional[Dict[str, str]] = None, up: Sequence[float] = ...,
          robust_confidence: float = ..., robust_agreement: bool = ..., robust_pseudo_count: float = ...,
          robust_multiscale: bool = ..., solver: str = ..., max_sweeps: int = ..., tolerance: float = ...,
          hard_confidence: float = ..., visibility: str = ..., cull_back_faces: bool = ...,
          unseen: str = ..., face_visibility: bool = ..., vertex_labels: bool = False,
          visibility_cache: Optional[Union[str, os.PathLike]] = None,
          threads: Optional[int] = None, progress: Progress = None) -> Result: ...

def label_scene(scene: Union[str, Scene], *, out: Optional[str] = None, likelihoods: Likelihoods = None,
                cameras: Optional[str] = None, classes: Optional[str] = None, images: Optional[str] = None,
                segmentation_model: Optional[str] = None, class_map: Optional[str] = None,
                max_memory: Union[None, int, str] = None, strict: bool = False, glb: bool = False,
                overlays: bool = False, fixed_labels: Union[None, npt.ArrayLike, str, os.PathLike] = None,
                method: str = ..., prior: str = ..., mu1: Optional[float] = None, mu2: Optional[float] = None,
                mu3: Optional[float] = None, coarse_smoothness: float = ..., data_epsilon: float = ...,
                cell_size: Optional[float] = None, cell_fraction: float = ..., azimuth_bins: int = ...,
                inclination_bins: int = ..., normalization: str = ..., frequency_weight: float = ...,
                orientation_weight: float = ..., prior_rounds: int = ..., prior_rounds_settle: float = ...,
                histograms_from: str = ...,
                orientation: Optional[Dict[str, str]] = None, up: Sequence[float] = ...,
                robust_confidence: float = ..., robust_agreement: bool = ..., robust_pseudo_count: float = ...,
                robust_multiscale: bool = ..., solver: str = ..., max_sweeps: int = ..., tolerance: float = ...,
                hard_confidence: float = ..., visibility: str = ..., cull_back_faces: bool = ...,
                unseen: str = ..., face_visibility: bool = ..., vertex_labels: bool = False,
                visibility_cache: Optional[Union[str, os.PathLike]] = None,
                threads: Optional[int] = None, progress: Progress = None) -> Result: ...

def data_costs(vertices: npt.ArrayLike, faces: npt.ArrayLike, views: Sequence[ViewLike],
               classes: Sequence[ClassLike], *, likelihoods: Likelihoods = None, data_epsilon: float = ...,
               hard_confidence: float = ..., visibility: str = ..., cull_back_faces: bool = ...,
               visibility_cache: Optional[Union[str, os.PathLike]] = None,
               threads: Optional[int] = None, progress: Progress = None
               ) -> Tuple[npt.NDArray[np.float32], npt.NDArray[np.float32], npt.NDArray[np.float32]]: ...

def prior_costs(prior: str, vertices: npt.ArrayLike, faces: npt.ArrayLike, classes: Sequence[ClassLike],
                data_costs: npt.ArrayLike, *, coarse_labels: Optional[npt.ArrayLike] = None,
                **options: Any) -> npt.NDArray[np.float32]: ...

def solve_potts(unary: npt.ArrayLike, edges: npt.ArrayLike, weights: npt.ArrayLike, *,
                labels: Optional[npt.ArrayLike] = None, max_sweeps: int = ..., tolerance: float = ...,
                solver: str = "sml", threads: int = 0) -> Tuple[npt.NDArray[np.int32], float, Dict[str, Any]]: ...

def render(vertices: npt.ArrayLike, faces: npt.ArrayLike, view: View, *, backend: str = "rasterize",
           cull_back_faces: bool = False) -> Tuple[npt.NDArray[np.int32], npt.NDArray[np.float32]]: ...

def evaluate(scene: Scene, labels: npt.ArrayLike, *, out: Optional[str] = None) -> Dict[str, Any]: ...

def synthesize(out: str, *, preset: str = "street", faces: int = ..., views: int = ..., width: int = ...,
               height: int = ..., seed: int = ..., difficulty: float = ..., dtype: str = ...) -> Dict[str, Any]: ...

def priors() -> List[Dict[str, Any]]: ...

def default_options() -> Dict[str, Any]: ...

def write_labeled_ply(path: str, vertices: npt.ArrayLike, faces: npt.ArrayLike, labels: npt.ArrayLike,
                      classes: Sequence[ClassLike], *, posteriors: Optional[npt.ArrayLike] = None,
                      origin: Optional[Sequence[float]] = None) -> None: ...
