"""photogram.camera: COLMAP-compatible camera models, the Camera record and the OpenCV pixel boundary.

Owns the camera models and the one place where OpenCV pixel coordinates are converted. It imports no
other photogram package, so every layer can use it.

- :mod:`.models`: stateless camera model classes (projection + distortion, analytic Jacobians,
  generic iterative undistortion) and the registry keyed by COLMAP name and id.
- :mod:`.camera`: :class:`Camera` (model name, image size, parameters) with conversions to and
  from calibration matrices and OpenCV ``(K, dist_coeffs)``.
- :mod:`.pixels`: the ±0.5 pixel conversion between OpenCV and COLMAP/photogram pixel coordinates.
"""

from .camera import Camera
from .models import (
    CAMERA_MODELS_BY_ID,
    CAMERA_MODELS_BY_NAME,
    CameraModel,
    FullOpenCVCameraModel,
    OpenCVCameraModel,
    OpenCVFisheyeCameraModel,
    PinholeCameraModel,
    RadialCameraModel,
    SimplePinholeCameraModel,
    SimpleRadialCameraModel,
    camera_model,
)
from .pixels import (
    OPENCV_PIXEL_OFFSET,
    calibration_matrix_from_opencv,
    calibration_matrix_to_opencv,
    pixels_from_opencv,
    pixels_to_opencv,
)

__all__ = [
    "CAMERA_MODELS_BY_ID",
    "CAMERA_MODELS_BY_NAME",
    "OPENCV_PIXEL_OFFSET",
    "Camera",
    "CameraModel",
    "FullOpenCVCameraModel",
    "OpenCVCameraModel",
    "OpenCVFisheyeCameraModel",
    "PinholeCameraModel",
    "RadialCameraModel",
    "SimplePinholeCameraModel",
    "SimpleRadialCameraModel",
    "calibration_matrix_from_opencv",
    "calibration_matrix_to_opencv",
    "camera_model",
    "pixels_from_opencv",
    "pixels_to_opencv",
]
