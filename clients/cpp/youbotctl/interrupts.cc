#include "clients/cpp/youbotctl/interrupts.h"

#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>

namespace youbot::ctl {
namespace {

sigset_t InterruptSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}

}  // namespace

Interrupts::Guard::Guard(Interrupts& owner) : owner_(owner) {
  std::lock_guard lock(owner_.mutex_);
  ++owner_.armed_;
}

Interrupts::Guard::~Guard() {
  std::lock_guard lock(owner_.mutex_);
  --owner_.armed_;
}

Interrupts::Interrupts() {
  sigset_t set = InterruptSignals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  watcher_ = std::jthread([this](std::stop_token stop) { Watch(stop); });
}

Interrupts::~Interrupts() = default;

void Interrupts::Watch(std::stop_token stop) {
  const sigset_t set = InterruptSignals();
  const timespec poll{0, 100'000'000};  // 100 ms, to notice the stop request
  while (!stop.stop_requested()) {
    siginfo_t info;
    if (sigtimedwait(&set, &info, &poll) < 0) continue;  // EAGAIN or EINTR
    std::unique_lock lock(mutex_);
    if (armed_ > 0 && !interrupted_) {
      interrupted_ = true;
      lock.unlock();
      changed_.notify_all();
      continue;
    }
    static constexpr char kMessage[] = "\ninterrupted\n";
    [[maybe_unused]] auto written = write(STDERR_FILENO, kMessage, sizeof kMessage - 1);
    std::_Exit(130);
  }
}

bool Interrupts::interrupted() const {
  std::lock_guard lock(mutex_);
  return interrupted_;
}

bool Interrupts::SleepFor(std::chrono::steady_clock::duration duration) {
  std::unique_lock lock(mutex_);
  return changed_.wait_for(lock, duration, [this] { return interrupted_; });
}

bool Interrupts::Wait(std::stop_token stop) {
  std::unique_lock lock(mutex_);
  return changed_.wait(lock, stop, [this] { return interrupted_; });
}

bool Interrupts::WaitForStop(std::stop_token stop, std::chrono::steady_clock::duration duration) {
  std::unique_lock lock(mutex_);
  return changed_.wait_for(lock, stop, duration, [] { return false; }) || stop.stop_requested();
}

}  // namespace youbot::ctl
