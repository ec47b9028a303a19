#include "recoil/core/plugin_crash.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstring>

#include "recoil/core/output_file.hpp"

namespace recoil {

namespace {

// The running plugin call's line, or null; per thread, because a fault is
// delivered to the thread that faulted.
thread_local const char* current_plugin_call = nullptr;

constexpr int kCrashSignals[] = {SIGSEGV, SIGBUS, SIGILL, SIGFPE};
struct sigaction previous_actions[sizeof kCrashSignals / sizeof kCrashSignals[0]];

void write_text(const char* text) {
  size_t left = std::strlen(text);
  while (left > 0) {
    const ssize_t n = ::write(STDERR_FILENO, text, left);
    if (n <= 0) return;
    text += n;
    left -= static_cast<size_t>(n);
  }
}

const char* crash_signal_name(int signal) {
  switch (signal) {
    case SIGSEGV: return "SIGSEGV";
    case SIGBUS: return "SIGBUS";
    case SIGILL: return "SIGILL";
    case SIGFPE: return "SIGFPE";
    default: return "a crash signal";
  }
}

// Set by the first thread to crash: several threads may fault at once (the
// same plugin bug on every worker), and one line is what we promise.
std::atomic<bool> crash_reported{false};

extern "C" void on_crash_signal(int signal) {
  if (crash_reported.exchange(true))
    for (;;) ::pause();  // the first crashing thread ends the process
  const char* call = current_plugin_call;
  write_text("\nrecoil: ");
  write_text(crash_signal_name(signal));
  write_text(call ? call : " outside any plugin call");
  write_text("\n");
  remove_partial_outputs_of_this_process();
  // End with the signal: whoever handled it before us (the default action, or
  // a sanitizer) gets it next, from the raise and, for a fault, again from the
  // faulting instruction once we return.
  for (size_t i = 0; i < sizeof kCrashSignals / sizeof kCrashSignals[0]; ++i)
    if (kCrashSignals[i] == signal) ::sigaction(signal, &previous_actions[i], nullptr);
  ::raise(signal);
}

}  // namespace

PluginCallMarker::PluginCallMarker(const char* crash_line) noexcept : previous_(current_plugin_call) {
  current_plugin_call = crash_line;
}

PluginCallMarker::~PluginCallMarker() { current_plugin_call = previous_; }

void report_plugin_crashes() {
  static bool installed = false;
  if (installed) return;
  installed = true;
  // An alternate stack for this (the main) thread, so that a plugin that
  // overflows its stack is reported too.
  static char alternate_stack[64 * 1024];
  stack_t stack{};
  stack.ss_sp = alternate_stack;
  stack.ss_size = sizeof alternate_stack;
  ::sigaltstack(&stack, nullptr);
  struct sigaction action {};
  action.sa_handler = on_crash_signal;
  action.sa_flags = SA_ONSTACK;
  sigemptyset(&action.sa_mask);
  for (size_t i = 0; i < sizeof kCrashSignals / sizeof kCrashSignals[0]; ++i)
    ::sigaction(kCrashSignals[i], &action, &previous_actions[i]);
}

}  // namespace recoil
