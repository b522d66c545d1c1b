# Segmentation backends and the object hull. OpenCV (imgproc, dnn) + Eigen only.
eta_library(eta_perception
  SOURCES segmenter.cpp instance_segmenter.cpp depth_plane_segmenter.cpp onnx_sam_segmenter.cpp hull.cpp
  DEPS eta_core eta_geometry eta_opencv Eigen3::Eigen nlohmann_json::nlohmann_json)
