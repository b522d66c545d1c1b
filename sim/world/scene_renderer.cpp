#include "sim/world/scene_renderer.hpp"

namespace eta::sim {

std::vector<DrawItem> SceneRenderer::ToItems(const std::vector<Drawable>& drawables) {
  std::vector<DrawItem> items;
  items.reserve(drawables.size());
  for (const Drawable& d : drawables) {
    auto it = handles_.find(d.mesh.get());
    if (it == handles_.end()) {
      const int handle = renderer_.UploadMesh(*d.mesh);
      it = handles_.emplace(d.mesh.get(), std::make_pair(d.mesh, handle)).first;
    }
    DrawItem item;
    item.mesh = it->second.second;
    item.model = d.pose.matrix().cast<float>();
    item.colour = d.colour;
    item.instance_id = d.instance_id;
    item.pattern = d.pattern;
    item.pattern_scale = d.pattern_scale;
    items.push_back(item);
  }
  return items;
}

RenderImages SceneRenderer::Render(const std::vector<Drawable>& drawables,
                                   const RenderRequest& request,
                                   const std::vector<LineBatch>& lines) {
  return renderer_.Render(ToItems(drawables), request, lines);
}

unsigned SceneRenderer::RenderToTexture(const std::vector<Drawable>& drawables,
                                        const std::vector<LineBatch>& lines,
                                        const RenderRequest& request) {
  return renderer_.RenderToTexture(ToItems(drawables), lines, request);
}

}  // namespace eta::sim
