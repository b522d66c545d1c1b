#include "ui/workbench.hpp"

#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>
#include <imgui_internal.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <opencv2/core.hpp>
#include <thread>
#include <vector>

#include "engine/core/error.hpp"
#include "sim/gl/context.hpp"
#include "sim/render/visualize.hpp"
#include "ui/panels/annotation_panel.hpp"
#include "ui/panels/camera_panel.hpp"
#include "ui/panels/control_panel.hpp"
#include "ui/panels/plots_panel.hpp"
#include "ui/panels/scene_panel.hpp"
#include "ui/panels/session_panel.hpp"
#include "ui/sim_worker.hpp"

namespace eta::ui {
namespace {

constexpr int kKeyF1 = 290;  // GLFW_KEY_F1: Dear ImGui 1.86 has no named F keys
constexpr int kKeyT = 'T';   // GLFW letter codes are ASCII
constexpr float kSplitter = 5.0f;
constexpr float kStatusHeight = 24.0f;

// Splitter positions in pixels; persisted as [EtaWorkbench][Layout] in the ini file.
struct Layout {
  float left = 270.0f;    // controls column
  float right = 430.0f;   // camera column
  float bottom = 200.0f;  // tab strip under the scene
};

void* LayoutReadOpen(ImGuiContext*, ImGuiSettingsHandler* handler, const char*) {
  return handler->UserData;
}

void LayoutReadLine(ImGuiContext*, ImGuiSettingsHandler*, void* entry, const char* line) {
  auto* layout = static_cast<Layout*>(entry);
  float v = 0.0f;
  if (std::sscanf(line, "left=%f", &v) == 1) layout->left = v;
  if (std::sscanf(line, "right=%f", &v) == 1) layout->right = v;
  if (std::sscanf(line, "bottom=%f", &v) == 1) layout->bottom = v;
}

void LayoutWriteAll(ImGuiContext*, ImGuiSettingsHandler* handler, ImGuiTextBuffer* out) {
  const auto* layout = static_cast<const Layout*>(handler->UserData);
  out->appendf("[%s][Layout]\nleft=%.0f\nright=%.0f\nbottom=%.0f\n\n", handler->TypeName,
               layout->left, layout->right, layout->bottom);
}

// A draggable bar between two regions; returns the drag delta along its axis.
float Splitter(const char* id, bool vertical, float length) {
  const ImVec2 size = vertical ? ImVec2(kSplitter, length) : ImVec2(length, kSplitter);
  ImGui::InvisibleButton(id, size);
  const bool active = ImGui::IsItemActive();
  if (active || ImGui::IsItemHovered()) {
    ImGui::SetMouseCursor(vertical ? ImGuiMouseCursor_ResizeEW : ImGuiMouseCursor_ResizeNS);
  }
  const ImVec2 min = ImGui::GetItemRectMin(), max = ImGui::GetItemRectMax();
  ImGui::GetWindowDrawList()->AddRectFilled(
      min, max, active ? IM_COL32(120, 160, 220, 255) : IM_COL32(55, 58, 66, 255));
  if (!active) return 0.0f;
  return vertical ? ImGui::GetIO().MouseDelta.x : ImGui::GetIO().MouseDelta.y;
}

bool BeginTab(const char* label, const std::string& wanted, const char* name, bool* first) {
  const ImGuiTabItemFlags flags =
      *first && wanted == name ? ImGuiTabItemFlags_SetSelected : ImGuiTabItemFlags_None;
  return ImGui::BeginTabItem(label, nullptr, flags);
}

// The panels and their layout; one instance per UI context.
class WorkbenchUi {
 public:
  explicit WorkbenchUi(const WorkbenchOptions& options)
      : options_(options), show_help_(options.show_help) {
    ImGuiSettingsHandler handler;
    handler.TypeName = "EtaWorkbench";
    handler.TypeHash = ImHashStr("EtaWorkbench");
    handler.ReadOpenFn = LayoutReadOpen;
    handler.ReadLineFn = LayoutReadLine;
    handler.WriteAllFn = LayoutWriteAll;
    handler.UserData = &layout_;
    ImGui::GetCurrentContext()->SettingsHandlers.push_back(handler);
    if (!options.annotator.empty()) annotation_.SetAnnotator(options.annotator);
    camera_.SetShowTruth(options.show_truth);
    if (!options.session.empty()) {
      session_.OpenNow(options.session, options.session_step >= 0 ? options.session_step : 0);
    }
    if (!options.compare_session.empty()) session_.OpenCompareNow(options.compare_session);
  }

  void Frame(SimWorker& worker, float width, float height) {
    const auto snapshot = worker.Latest();
    const ImGuiIO& io = ImGui::GetIO();
    const bool keyboard_free = !io.WantTextInput;
    const float body = height - kStatusHeight;
    // Keep every region usable whatever the window size (640x480 up).
    layout_.left = std::clamp(layout_.left, 200.0f, std::max(200.0f, width * 0.4f));
    layout_.right =
        std::clamp(layout_.right, 240.0f, std::max(240.0f, width - layout_.left - 220.0f));
    layout_.bottom = std::clamp(layout_.bottom, 90.0f, std::max(90.0f, body - 180.0f));
    const float centre = width - layout_.left - layout_.right - 2 * kSplitter;

    ImGui::SetNextWindowPos(ImVec2(0, 0));
    ImGui::SetNextWindowSize(ImVec2(width, body));
    ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0, 0));
    ImGui::PushStyleVar(ImGuiStyleVar_ItemSpacing, ImVec2(0, 0));
    ImGui::Begin("Workbench", nullptr,
                 ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove |
                     ImGuiWindowFlags_NoBringToFrontOnFocus | ImGuiWindowFlags_NoSavedSettings |
                     ImGuiWindowFlags_NoBackground);  // the clear colour is the background:
                                                      // one full-screen blend less (llvmpipe)
    ImGui::PopStyleVar(2);
    ImGui::PushStyleVar(ImGuiStyleVar_ItemSpacing, ImVec2(0, 0));
    const Layout before = layout_;

    Region("Controls", layout_.left, body,
           [&](float, float) { control_.Draw(*snapshot, worker, keyboard_free); });
    ImGui::SameLine(0, 0);
    layout_.left += Splitter("##split_left", true, body);
    ImGui::SameLine(0, 0);

    ImGui::BeginGroup();
    const float scene_height = body - layout_.bottom - kSplitter;
    ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0, 0));
    ImGui::BeginChild("Scene", ImVec2(centre, scene_height), false,
                      ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse);
    scene_.Draw(*snapshot, centre, scene_height);
    ImGui::EndChild();
    ImGui::PopStyleVar();
    layout_.bottom -= Splitter("##split_bottom", false, centre);
    Region("Strip", centre, layout_.bottom, [&](float w, float h) { DrawStrip(*snapshot, w, h); });
    ImGui::EndGroup();
    ImGui::SameLine(0, 0);
    layout_.right -= Splitter("##split_right", true, body);
    ImGui::SameLine(0, 0);
    Region("Camera", layout_.right, body,
           [&](float w, float h) { DrawCamera(*snapshot, worker, w, h, keyboard_free); });
    ImGui::PopStyleVar();
    ImGui::End();
    if (before.left != layout_.left || before.right != layout_.right ||
        before.bottom != layout_.bottom) {
      ImGui::MarkIniSettingsDirty();
    }

    if (ImGui::IsKeyPressed(kKeyF1)) show_help_ = !show_help_;
    // Here, not in the camera panel: the toggle works whichever camera tab is shown.
    if (keyboard_free && ImGui::IsKeyPressed(kKeyT)) camera_.ToggleTruth();
    if (show_help_) DrawHelp(width, height);
    DrawStatus(*snapshot, worker, width, body);
    first_frame_ = false;
  }
  ScenePanel& scene() { return scene_; }

 private:
  template <typename DrawFn>
  void Region(const char* id, float w, float h, DrawFn draw) {
    ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(8, 6));
    ImGui::PushStyleVar(ImGuiStyleVar_ItemSpacing, ImVec2(8, 4));
    ImGui::BeginChild(id, ImVec2(w, h), false, ImGuiWindowFlags_AlwaysUseWindowPadding);
    const ImVec2 inner = ImGui::GetContentRegionAvail();
    draw(inner.x, inner.y);
    ImGui::EndChild();
    ImGui::PopStyleVar(2);
  }

  void DrawStrip(const WorkbenchSnapshot& snapshot, float w, float h) {
    if (!ImGui::BeginTabBar("strip")) return;
    const float inner = h - ImGui::GetFrameHeightWithSpacing();
    if (BeginTab("Plots", options_.bottom_tab, "plots", &first_frame_)) {
      plots_.Draw(snapshot, w, inner);
      ImGui::EndTabItem();
    }
    if (BeginTab("Step log", options_.bottom_tab, "log", &first_frame_)) {
      ImGui::BeginChild("log");
      for (const auto& line : snapshot.step_log) ImGui::TextUnformatted(line.c_str());
      if (snapshot.step_log.size() != log_lines_) ImGui::SetScrollHereY(1.0f);
      log_lines_ = snapshot.step_log.size();
      ImGui::EndChild();
      ImGui::EndTabItem();
    }
    if (BeginTab("Sessions", options_.bottom_tab, "sessions", &first_frame_)) {
      session_.Draw(snapshot.session_dir, w, inner);
      ImGui::EndTabItem();
    }
    ImGui::EndTabBar();
  }

  void DrawCamera(const WorkbenchSnapshot& snapshot, SimWorker& worker, float w, float h,
                  bool keyboard_free) {
    // The camera column shows the browsed session step when one is selected, else the live view.
    DisplayedView live;
    const DisplayedView* view = session_.Selected();
    if (view != nullptr) {
      if (ImGui::SmallButton("show live view")) session_view_off_ = true;
      ImGui::SameLine();
      ImGui::TextDisabled("(session step from the browser)");
    }
    if (view == nullptr || session_view_off_) {
      live = LiveView(snapshot);
      view = &live;
      if (session_.Selected() != nullptr) {
        if (ImGui::SmallButton("show session step")) session_view_off_ = false;
      }
    }
    const AnnotationMetric* metric = snapshot.annotation_metric &&
                                             snapshot.annotation_metric->session == view->session &&
                                             snapshot.annotation_metric->step == view->session_step
                                         ? &*snapshot.annotation_metric
                                         : nullptr;
    if (!ImGui::BeginTabBar("camera")) return;
    const float inner = h - ImGui::GetCursorPosY() - ImGui::GetFrameHeightWithSpacing();
    if (BeginTab("Views", options_.camera_tab, "views", &first_frame_)) {
      camera_.Draw(*view, metric, w, inner);
      ImGui::EndTabItem();
    }
    if (BeginTab("Annotate", options_.camera_tab, "annotate", &first_frame_)) {
      annotation_.Draw(*view, metric, worker, w, inner, keyboard_free);
      ImGui::EndTabItem();
    }
    ImGui::EndTabBar();
  }

  void DrawHelp(float width, float height) {
    ImGui::SetNextWindowPos(ImVec2(width * 0.5f, height * 0.45f), ImGuiCond_Always,
                            ImVec2(0.5f, 0.5f));
    ImGui::SetNextWindowBgAlpha(0.94f);
    ImGui::Begin("Shortcuts (F1)", &show_help_,
                 ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoSavedSettings);
    const char* lines[][2] = {
        {"Right arrow", "step the loop: one viewpoint (or execute the decided grasp)"},
        {"Space", "run the episode / pause it"},
        {"R", "reset the object (reload the scenario)"},
        {"N", "next object of the catalogue"},
        {"A", "adapt GNet now on the episode's pseudo-labels"},
        {"T", "show / hide the ground-truth rectangles in the camera view"},
        {"Esc", "STOP the real robot (when it is the active backend)"},
        {"F1", "this help"},
        {"3D view", "left drag orbit, right or shift+left drag pan, scroll zoom,"},
        {"", "double-click focus on the surface under the cursor"},
        {"Views tab", "hover a candidate (image or table) for its criteria, terms and S;"},
        {"", "click a column header to sort the table"},
        {"Annotate tab", "drag along the closing axis to draw a rectangle; drag its handles"},
        {"", "(finger ends, jaw) to edit, its inside to move; Delete removes it"},
        {"Sessions tab", "open a session, scrub with the slider, Replay; open B to compare"},
        {"Splitters", "drag the bars between the panels; the layout is remembered"},
    };
    if (ImGui::BeginTable("keys", 2)) {
      for (const auto& line : lines) {
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::TextColored(ImVec4(1.0f, 0.85f, 0.4f, 1.0f), "%s", line[0]);
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(line[1]);
      }
      ImGui::EndTable();
    }
    ImGui::End();
  }

  void DrawStatus(const WorkbenchSnapshot& snapshot, SimWorker& worker, float width, float top) {
    ImGui::SetNextWindowPos(ImVec2(0, top));
    ImGui::SetNextWindowSize(ImVec2(width, kStatusHeight));
    ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(8, 4));
    ImGui::Begin(
        "Status", nullptr,
        ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings);
    ImGui::PopStyleVar();
    char state[64];
    if (snapshot.running) {
      std::snprintf(state, sizeof(state), "running %.1f steps/s", snapshot.steps_per_second);
    } else {
      std::snprintf(state, sizeof(state), "%s", worker.Busy() ? "worker busy" : "worker idle");
    }
    ImGui::Text("%s  |  %s  |  %s  |  %.0f fps  |  F1 help", snapshot.status.c_str(), state,
                snapshot.session_dir.empty()
                    ? "not recording"
                    : ("recording " + snapshot.session_dir.string()).c_str(),
                ImGui::GetIO().Framerate);
    ImGui::End();
  }

  WorkbenchOptions options_;
  Layout layout_;
  ControlPanel control_;
  ScenePanel scene_;
  CameraPanel camera_;
  AnnotationPanel annotation_;
  PlotsPanel plots_;
  SessionPanel session_;
  bool show_help_ = false;
  bool first_frame_ = true;
  bool session_view_off_ = false;
  size_t log_lines_ = 0;
};

void SetUpStyle() {
  ImGui::StyleColorsDark();
  ImGuiStyle& style = ImGui::GetStyle();
  style.WindowRounding = 0.0f;
  style.ChildRounding = 0.0f;
  style.FrameRounding = 3.0f;
  style.WindowBorderSize = 0.0f;
}

// Dear ImGui 1.86 samples key state once per frame, so a press and release that land between two
// frames (a quick tap while the worker is busy, synthetic input) would be lost. The window's key
// callback records presses; the next frame sees each recorded key down for that one frame.
struct KeyTaps {
  GLFWkeyfun chained = nullptr;  // the ImGui backend's callback
  std::vector<int> pressed;
};

void RecordKeyTap(GLFWwindow* window, int key, int scancode, int action, int mods) {
  auto* taps = static_cast<KeyTaps*>(glfwGetWindowUserPointer(window));
  if (taps != nullptr) {
    if (action == GLFW_PRESS && key >= 0 && key < 512) taps->pressed.push_back(key);
    if (taps->chained != nullptr) taps->chained(window, key, scancode, action, mods);
  }
}

void ClearToWindowBackground() {
  const ImVec4 c = ImGui::GetStyle().Colors[ImGuiCol_WindowBg];
  glClearColor(c.x, c.y, c.z, 1.0f);
}

WorkerOptions MakeWorkerOptions(const WorkbenchOptions& options) {
  WorkerOptions worker;
  worker.weights = options.weights;
  worker.loop_settings = options.loop;
  worker.adapt = options.adapt;
  worker.source_cache = options.source_cache;
  worker.record_session = options.record_session;
  worker.encoder = options.encoder;
  worker.auto_adapt = options.auto_adapt;
  worker.real_robot = options.real_robot;
  // With an encoder the loop starts where the knowledge module says (the method's default).
  if (!options.encoder.empty()) worker.loop_settings.strategy = StartStrategy::kKnowledge;
  return worker;
}

}  // namespace

int RunWorkbenchWindow(const sim::ObjectCatalogue& catalogue, const WorkbenchOptions& options) {
  sim::WindowContext window(options.width, options.height, "ETA Workbench");
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  const std::string ini = options.layout_file.string();
  ImGui::GetIO().IniFilename = ini.empty() ? nullptr : ini.c_str();
  SetUpStyle();
  ImGui_ImplGlfw_InitForOpenGL(window.window(), true);
  ImGui_ImplOpenGL3_Init("#version 330");
  KeyTaps taps;
  glfwSetWindowUserPointer(window.window(), &taps);
  taps.chained = glfwSetKeyCallback(window.window(), RecordKeyTap);
  {
    SimWorker worker(catalogue, options.scenario, MakeWorkerOptions(options));
    WorkbenchUi ui(options);
    // The self-measurement: phases of `measure_seconds` each, after the start-up work is done.
    enum class Phase { kStartUp, kIdle, kOrbit, kRun, kDone };
    Phase phase = options.measure_seconds > 0 ? Phase::kStartUp : Phase::kDone;
    const bool measuring = phase != Phase::kDone;
    if (measuring) glfwSwapInterval(0);  // uncapped: the figure is what the UI thread can draw
    using Clock = std::chrono::steady_clock;
    Clock::time_point phase_start = Clock::now();
    int frames = 0;
    uint64_t steps_at_start = 0;
    double idle_fps = 0, orbit_fps = 0, run_fps = 0, run_steps_per_s = 0;
    // CPU time of the whole process (UI thread, llvmpipe's threads, the worker) per phase: on this
    // shared machine wall-clock rates depend on the load; CPU per frame / step does much less.
    const auto process_cpu_s = [] {
      timespec t{};
      clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
      return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
    };
    double cpu_start = 0, idle_cpu_ms = 0, orbit_cpu_ms = 0, run_cpu_ms_per_step = 0;
    const auto seconds = [&] {
      return std::chrono::duration<double>(Clock::now() - phase_start).count();
    };
    Clock::time_point frame_start = Clock::now();
    while (!window.ShouldClose()) {
      // Frame cap while the loop runs (not while measuring the idle and orbit rates).
      const auto latest = worker.Latest();
      if (latest->running && options.max_fps_running > 0 && (!measuring || phase == Phase::kRun)) {
        std::this_thread::sleep_until(
            frame_start + std::chrono::duration_cast<Clock::duration>(
                              std::chrono::duration<double>(1.0 / options.max_fps_running)));
      }
      frame_start = Clock::now();
      if (!measuring && !worker.Busy() && !ImGui::IsAnyMouseDown()) {
        // Nothing moves by itself: wait for input (or the next replay tick) instead of spinning,
        // so the worker and the rest of the machine keep the CPU.
        glfwWaitEventsTimeout(0.03);
      } else {
        glfwPollEvents();
      }
      ImGui_ImplOpenGL3_NewFrame();
      ImGui_ImplGlfw_NewFrame();
      ImGuiIO& io = ImGui::GetIO();
      for (int key : taps.pressed) io.KeysDown[key] = true;
      ImGui::NewFrame();
      for (int key : taps.pressed)
        io.KeysDown[key] = glfwGetKey(window.window(), key) == GLFW_PRESS;
      taps.pressed.clear();
      int w = 0, h = 0;
      glfwGetFramebufferSize(window.window(), &w, &h);
      if (phase == Phase::kOrbit) ui.scene().Orbit(2.0f);
      ui.Frame(worker, static_cast<float>(w), static_cast<float>(h));
      ImGui::Render();
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
      glViewport(0, 0, w, h);
      ClearToWindowBackground();
      glClear(GL_COLOR_BUFFER_BIT);
      ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
      window.SwapBuffers();
      if (!measuring) continue;
      ++frames;
      const auto snapshot = worker.Latest();
      switch (phase) {
        case Phase::kStartUp:
          if (!worker.Busy() && snapshot->version > 0 && seconds() > 1.0) {
            if (snapshot->loop_available && snapshot->visited.empty()) {
              worker.Post(WorkerCommand::Of(WorkerCommand::Kind::kStep));
              worker.Post(WorkerCommand::Of(WorkerCommand::Kind::kStep));
              break;
            }
            phase = Phase::kIdle;
            phase_start = Clock::now();
            cpu_start = process_cpu_s();
            frames = 0;
          }
          break;
        case Phase::kIdle:
          if (seconds() >= options.measure_seconds) {
            idle_fps = frames / seconds();
            idle_cpu_ms = 1e3 * (process_cpu_s() - cpu_start) / frames;
            phase = Phase::kOrbit;
            phase_start = Clock::now();
            cpu_start = process_cpu_s();
            frames = 0;
          }
          break;
        case Phase::kOrbit:
          if (seconds() >= options.measure_seconds) {
            orbit_fps = frames / seconds();
            orbit_cpu_ms = 1e3 * (process_cpu_s() - cpu_start) / frames;
            phase = snapshot->loop_available ? Phase::kRun : Phase::kDone;
            phase_start = Clock::now();
            cpu_start = process_cpu_s();
            frames = 0;
            steps_at_start = snapshot->loop_steps_total;
          }
          break;
        case Phase::kRun:
          // Keep the loop busy: a finished episode starts over on the same object.
          if (!snapshot->running && !worker.Busy()) {
            if (snapshot->episode_done) {
              WorkerCommand load = WorkerCommand::Of(WorkerCommand::Kind::kLoadScenario);
              load.scenario = snapshot->scenario;
              worker.Post(load);
            }
            worker.Post(WorkerCommand::Of(WorkerCommand::Kind::kRun));
          }
          if (seconds() >= options.measure_seconds) {
            run_fps = frames / seconds();
            const double steps = static_cast<double>(snapshot->loop_steps_total - steps_at_start);
            run_steps_per_s = steps / seconds();
            run_cpu_ms_per_step = steps > 0 ? 1e3 * (process_cpu_s() - cpu_start) / steps : 0.0;
            phase = Phase::kDone;
          }
          break;
        case Phase::kDone:
          break;
      }
      if (phase == Phase::kDone) {
        std::printf(
            "workbench %dx%d: idle %.1f fps (%.1f ms process CPU per frame), orbiting %.1f fps "
            "(%.1f ms), running %.1f fps (cap %.0f) with %.2f loop steps/s including object "
            "reloads, %.2f within runs (%.0f ms process CPU per step, UI frames included)\n",
            w, h, idle_fps, idle_cpu_ms, orbit_fps, orbit_cpu_ms, run_fps, options.max_fps_running,
            run_steps_per_s, snapshot->steps_per_second, run_cpu_ms_per_step);
        std::fflush(stdout);
        break;
      }
    }
  }  // the worker (and the UI's GL objects) go before the context
  glfwSetKeyCallback(window.window(), taps.chained);
  glfwSetWindowUserPointer(window.window(), nullptr);
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();  // writes the ini (layout) file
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
  // Torn down however the screenshot ends (a bad --session throws from inside it), so the next
  // screenshot in the same process starts from a clean ImGui.
  struct Teardown {
    GLuint framebuffer, colour;
    ~Teardown() {
      ImGui_ImplOpenGL3_Shutdown();
      ImGui::DestroyContext();
      glDeleteTextures(1, &colour);
      glDeleteFramebuffers(1, &framebuffer);
    }
  } teardown{framebuffer, colour};
  cv::Mat rgb;
  {
    SimWorker worker(catalogue, options.scenario, MakeWorkerOptions(options));
    // Waits until the queued commands (and a run) are done, at most 300 s.
    const auto settle = [&worker] {
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
      while (worker.Busy() && std::chrono::steady_clock::now() < deadline) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    };
    for (size_t i = 0; i < options.screenshot_then.size(); ++i) {
      worker.Post(WorkerCommand::Of(WorkerCommand::Kind::kRun));
      settle();
      // Each object placed anew (the next seed), as a revisit would be.
      WorkerCommand load = WorkerCommand::Of(WorkerCommand::Kind::kLoadScenario);
      load.scenario = options.scenario;
      load.scenario.object = options.screenshot_then[i];
      load.scenario.seed = options.scenario.seed + i + 1;
      worker.Post(load);
      worker.Post(WorkerCommand::Of(WorkerCommand::Kind::kMoveToView));
      settle();
    }
    for (int i = 0; i < options.screenshot_steps; ++i) {
      worker.Post(WorkerCommand::Of(WorkerCommand::Kind::kStep));
    }
    // The start-up commands (load, move to t1) and the steps finish before the picture.
    settle();
    WorkbenchUi ui(options);
    // A few frames so ImGui settles window sizes; fixed delta time keeps frames identical.
    for (int frame = 0; frame < 4; ++frame) {
      io.DeltaTime = 1.0f / 60.0f;
      ImGui_ImplOpenGL3_NewFrame();
      ImGui::NewFrame();
      ui.Frame(worker, static_cast<float>(w), static_cast<float>(h));
      ImGui::Render();
      glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
      glViewport(0, 0, w, h);
      ClearToWindowBackground();
      glClear(GL_COLOR_BUFFER_BIT);
      ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    }
    cv::Mat bottom_up(h, w, CV_8UC3);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
    glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, bottom_up.data);
    cv::flip(bottom_up, rgb, 0);
  }
  sim::WritePng(png_path, rgb);
}

}  // namespace eta::ui
