#pragma once
// The current camera view: RGB, colour-mapped depth and the object mask, with the depth under the
// cursor.
#include "ui/gl_texture.hpp"
#include "ui/sim_worker.hpp"

namespace eta::ui {

class CameraPanel {
 public:
  void Draw(const WorkbenchSnapshot& snapshot, float width);

 private:
  uint64_t uploaded_version_ = 0;
  GlTexture rgb_, depth_, mask_;
};

}  // namespace eta::ui
