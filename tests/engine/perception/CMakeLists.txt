eta_test(eta_perception_tests
  SOURCES instance_segmenter_test.cpp depth_plane_segmenter_test.cpp hull_test.cpp
          onnx_sam_segmenter_test.cpp cornell_segmentation_test.cpp
  DEPS eta_perception)
