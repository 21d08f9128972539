// Ctrl-C (SIGINT) and SIGTERM for youbotctl, without a signal handler or global state.
//
// The constructor blocks both signals in the calling thread, so it must run in main()
// before any other thread exists (gRPC's threads then inherit the mask). A watcher thread
// takes the signals with sigtimedwait. While a command holds an Interrupts::Guard, the
// first signal is recorded and wakes the waiters, so the command can stop cleanly (stop
// the base, cancel the mission). Any other signal ends the process at once with 130.
#ifndef YOUBOT_CLIENTS_CPP_YOUBOTCTL_INTERRUPTS_H_
#define YOUBOT_CLIENTS_CPP_YOUBOTCTL_INTERRUPTS_H_

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <stop_token>
#include <thread>

namespace youbot::ctl {

class Interrupts {
 public:
  class Guard {
   public:
    explicit Guard(Interrupts& owner);
    ~Guard();
    Guard(const Guard&) = delete;
    Guard& operator=(const Guard&) = delete;

   private:
    Interrupts& owner_;
  };

  Interrupts();
  ~Interrupts();
  Interrupts(const Interrupts&) = delete;
  Interrupts& operator=(const Interrupts&) = delete;

  // While the guard lives, the first interrupt is handed to the command.
  [[nodiscard]] Guard Arm() { return Guard(*this); }

  bool interrupted() const;
  // Sleeps up to `duration`; true when an interrupt came (at once if one already had).
  bool SleepFor(std::chrono::steady_clock::duration duration);
  // Waits for an interrupt or for `stop`; true when an interrupt came.
  bool Wait(std::stop_token stop);
  // Waits up to `duration` for `stop`; true when it was requested.
  bool WaitForStop(std::stop_token stop, std::chrono::steady_clock::duration duration);

 private:
  void Watch(std::stop_token stop);

  mutable std::mutex mutex_;
  std::condition_variable_any changed_;
  int armed_ = 0;
  bool interrupted_ = false;
  std::jthread watcher_;  // last: it stops and joins before the members above go
};

}  // namespace youbot::ctl

#endif  // YOUBOT_CLIENTS_CPP_YOUBOTCTL_INTERRUPTS_H_
