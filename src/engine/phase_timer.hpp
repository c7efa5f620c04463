#pragma once
// Wall time per phase of the step loop; the same timers feed bench/ and run summaries.
#include <array>
#include <chrono>
#include <string_view>

namespace dustdem {

enum class Phase { Drift, Neighbours, Contacts, Forces, Removal, GatherKick, Observers, Count };

inline constexpr std::array<std::string_view, static_cast<int>(Phase::Count)> kPhaseNames = {
    "kick+drift+wrap", "neighbour rebuild", "contact detection", "contact forces", "contact removal",
    "gather+second kick", "observers"};

class PhaseTimers {
 public:
  class Scope {
   public:
    Scope(PhaseTimers& t, Phase p) : t_(t), p_(p), start_(std::chrono::steady_clock::now()) {}
    ~Scope() { t_.seconds_[static_cast<int>(p_)] += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    PhaseTimers& t_;
    Phase p_;
    std::chrono::steady_clock::time_point start_;
  };
  Scope time(Phase p) { return Scope(*this, p); }
  template <class Work>
  void run(Phase p, Work&& work) {
    const Scope scope(*this, p);
    work();
  }
  double seconds(Phase p) const { return seconds_[static_cast<int>(p)]; }
  double total() const {
    double s = 0;
    for (double v : seconds_) s += v;
    return s;
  }
  void reset() { seconds_.fill(0.0); }

 private:
  std::array<double, static_cast<int>(Phase::Count)> seconds_{};
};

}  // namespace dustdem
