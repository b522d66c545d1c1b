#pragma once
// Renders SimScene drawables with one Renderer, uploading each mesh once. Lives on the thread (and
// GL context) that created it.
#include <unordered_map>
#include <vector>

#include "sim/render/renderer.hpp"
#include "sim/world/scene.hpp"

namespace eta::sim {

class SceneRenderer {
 public:
  SceneRenderer() = default;

  RenderImages Render(const std::vector<Drawable>& drawables, const RenderRequest& request,
                      const std::vector<LineBatch>& lines = {});
  unsigned RenderToTexture(const std::vector<Drawable>& drawables,
                           const std::vector<LineBatch>& lines, const RenderRequest& request);
  Renderer& renderer() { return renderer_; }

 private:
  std::vector<DrawItem> ToItems(const std::vector<Drawable>& drawables);

  Renderer renderer_;
  // Keyed by mesh address; the shared_ptr keeps the mesh alive so the address is never reused.
  std::unordered_map<const TriangleMesh*, std::pair<std::shared_ptr<const TriangleMesh>, int>>
      handles_;
};

}  // namespace eta::sim
