#include "ui/workbench.hpp"

#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <opencv2/core.hpp>
#include <thread>

#include "engine/core/error.hpp"
#include "sim/gl/context.hpp"
#include "sim/render/visualize.hpp"
#include "ui/panels/camera_panel.hpp"
#include "ui/panels/control_panel.hpp"
#include "ui/panels/scene_panel.hpp"
#include "ui/sim_worker.hpp"

namespace eta::ui {
namespace {

constexpr ImGuiWindowFlags kFixedWindow =
    ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse;

// The panels and their layout; one instance per UI context.
class WorkbenchUi {
 public:
  explicit WorkbenchUi(bool show_help) : show_help_(show_help) {}
  void Frame(SimWorker& worker, float width, float height) {
    const auto snapshot = worker.Latest();
    const float left = std::clamp(width * 0.22f, 260.0f, 360.0f);
    const float right = std::clamp(width * 0.25f, 260.0f, 480.0f);
    const float status_height = 26.0f;
    const float body = height - status_height;

    ImGui::SetNextWindowPos(ImVec2(0, 0));
    ImGui::SetNextWindowSize(ImVec2(left, body));
    ImGui::Begin("Controls", nullptr, kFixedWindow);
    control_.Draw(*snapshot, worker);
    ImGui::End();

    ImGui::SetNextWindowPos(ImVec2(left, 0));
    ImGui::SetNextWindowSize(ImVec2(width - left - right, body));
    ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0, 0));
    ImGui::Begin("Scene", nullptr, kFixedWindow | ImGuiWindowFlags_NoScrollbar);
    const ImVec2 available = ImGui::GetContentRegionAvail();
    scene_.Draw(*snapshot, available.x, available.y);
    ImGui::End();
    ImGui::PopStyleVar();

    ImGui::SetNextWindowPos(ImVec2(width - right, 0));
    ImGui::SetNextWindowSize(ImVec2(right, body));
    ImGui::Begin("Camera", nullptr, kFixedWindow);
    camera_.Draw(*snapshot, ImGui::GetContentRegionAvail().x);
    ImGui::End();

    // F1 (GLFW key code 290: Dear ImGui 1.86 has no named F keys) toggles the shortcut help.
    if (ImGui::IsKeyPressed(290)) show_help_ = !show_help_;
    if (show_help_) {
      ImGui::SetNextWindowPos(ImVec2(width * 0.5f, height * 0.4f), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
      ImGui::Begin("Shortcuts (F1)", &show_help_, ImGuiWindowFlags_AlwaysAutoResize);
      ImGui::TextUnformatted("Right arrow   step the loop one viewpoint (or execute the grasp)");
      ImGui::TextUnformatted("Space         run the episode to its end");
      ImGui::TextUnformatted("F1            this help");
      ImGui::TextUnformatted("3D view       left drag orbit, right or shift+left drag pan,");
      ImGui::TextUnformatted("              scroll zoom, double-click focus on the object");
      ImGui::TextUnformatted("Camera view   hover a candidate for its criteria, terms and S");
      ImGui::End();
    }

    ImGui::SetNextWindowPos(ImVec2(0, body));
    ImGui::SetNextWindowSize(ImVec2(width, status_height));
    ImGui::Begin("Status", nullptr, kFixedWindow | ImGuiWindowFlags_NoTitleBar);
    ImGui::Text("%s   |   %s   |   %.0f fps", snapshot->status.c_str(),
                worker.Busy() ? "worker busy" : "worker idle", ImGui::GetIO().Framerate);
    ImGui::End();
  }

 private:
  ControlPanel control_;
  ScenePanel scene_;
  CameraPanel camera_;
  bool show_help_ = false;
};

void SetUpStyle() {
  ImGui::StyleColorsDark();
  ImGuiStyle& style = ImGui::GetStyle();
  style.WindowRounding = 0.0f;
  style.FrameRounding = 3.0f;
}

}  // namespace

int RunWorkbenchWindow(const sim::ObjectCatalogue& catalogue, const WorkbenchOptions& options) {
  sim::WindowContext window(options.width, options.height, "ETA Workbench");
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // the layout is computed from the window size
  SetUpStyle();
  ImGui_ImplGlfw_InitForOpenGL(window.window(), true);
  ImGui_ImplOpenGL3_Init("#version 330");
  {
    SimWorker worker(catalogue, options.scenario, options.weights);
    WorkbenchUi ui(options.show_help);
    while (!window.ShouldClose()) {
      glfwPollEvents();
      ImGui_ImplOpenGL3_NewFrame();
      ImGui_ImplGlfw_NewFrame();
      ImGui::NewFrame();
      int w = 0, h = 0;
      glfwGetFramebufferSize(window.window(), &w, &h);
      ui.Frame(worker, static_cast<float>(w), static_cast<float>(h));
      ImGui::Render();
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
      glViewport(0, 0, w, h);
      glClearColor(0.1f, 0.1f, 0.1f, 1.0f);
      glClear(GL_COLOR_BUFFER_BIT);
      ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
      window.SwapBuffers();
    }
  }  // the worker (and the UI's GL objects) go before the context
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  return 0;
}

void RenderWorkbenchScreenshot(const sim::ObjectCatalogue& catalogue,
                               const WorkbenchOptions& options, const std::string& png_path) {
  auto context = sim::CreateHeadlessContext();
  const int w = options.width, h = options.height;
  GLuint framebuffer = 0, colour = 0;
  glGenFramebuffers(1, &framebuffer);
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
  glGenTextures(1, &colour);
  glBindTexture(GL_TEXTURE_2D, colour);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, colour, 0);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    Fail(ErrorKind::kResource, "GUI screenshot", "offscreen framebuffer incomplete");
  }
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;
  io.DisplaySize = ImVec2(static_cast<float>(w), static_cast<float>(h));
  SetUpStyle();
  ImGui_ImplOpenGL3_Init("#version 330");
  cv::Mat rgb;
  {
    SimWorker worker(catalogue, options.scenario, options.weights);
    for (int i = 0; i < options.screenshot_steps; ++i) {
      worker.Post(WorkerCommand{WorkerCommand::Kind::kStep, {}, 0});
    }
    // The start-up commands (load, move to t1) finish before the picture is taken.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (worker.Busy() && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    WorkbenchUi ui(options.show_help);
    // A few frames so ImGui settles window sizes; fixed delta time keeps frames identical.
    for (int frame = 0; frame < 3; ++frame) {
      io.DeltaTime = 1.0f / 60.0f;
      ImGui_ImplOpenGL3_NewFrame();
      ImGui::NewFrame();
      ui.Frame(worker, static_cast<float>(w), static_cast<float>(h));
      ImGui::Render();
      glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
      glViewport(0, 0, w, h);
      glClearColor(0.1f, 0.1f, 0.1f, 1.0f);
      glClear(GL_COLOR_BUFFER_BIT);
      ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    }
    cv::Mat bottom_up(h, w, CV_8UC3);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
    glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, bottom_up.data);
    cv::flip(bottom_up, rgb, 0);
  }
  ImGui_ImplOpenGL3_Shutdown();
  ImGui::DestroyContext();
  glDeleteTextures(1, &colour);
  glDeleteFramebuffers(1, &framebuffer);
  sim::WritePng(png_path, rgb);
}

}  // namespace eta::ui
