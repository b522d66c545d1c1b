#pragma once
// The session browser: open a recorded session, scrub through its steps, replay them, and compare
// two sessions' decisions step by step and per object. The selected step can be shown (and
// annotated) in the camera panel; steps are decoded off the UI thread.
#include <array>
#include <future>
#include <optional>
#include <string>

#include "engine/session/session.hpp"
#include "ui/displayed_view.hpp"

namespace eta::ui {

class SessionPanel {
 public:
  // Opens `dir` and decodes `step` before returning (the headless screenshot path).
  void OpenNow(const std::filesystem::path& dir, int step);
  // Opens `dir` as the session B to compare with (throws on a bad session).
  void OpenCompareNow(const std::filesystem::path& dir);
  // `live_session`: the worker's recording, offered as the default path.
  void Draw(const std::filesystem::path& live_session, float width, float height);
  // The step to show in the camera panel, or null for the live view.
  const DisplayedView* Selected() const;
  bool showing_session() const { return show_in_camera_ && view_.has_value(); }
  // Re-reads the open sessions (new steps, new annotations).
  void Reload();

 private:
  void Open(int which, const std::filesystem::path& dir);
  void RequestStep(int position);
  void PollLoad();
  void DrawCompare(float height);

  std::array<char, 512> path_a_{};
  std::array<char, 512> path_b_{};
  std::optional<SessionReader> a_, b_;
  int position_ = 0;  // into a_->steps()
  bool playing_ = false;
  float rate_ = 2.0f;  // replay, steps per second
  double next_advance_s_ = 0.0;
  std::future<DisplayedView> pending_;
  int pending_position_ = -1;
  std::optional<DisplayedView> view_;
  bool show_in_camera_ = true;
  std::string error_;
};

}  // namespace eta::ui
