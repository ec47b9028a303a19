// Which plugin crashed the process. A plugin is native code in our address
// space: a bug in it (a wild pointer, a misaligned load) ends the process with
// SIGSEGV, SIGBUS, SIGILL or SIGFPE, and nothing would say whose it was.
//
// Every call into a plugin (create, reset, step, destroy) sets a per-thread
// marker for its duration: one pointer store before and after the call, so
// the hot loop does not notice. report_plugin_crashes() installs handlers for
// those four signals that write ONE line to stderr,
//   recoil: SIGSEGV in the trigger plugin 'segfault' (/path/trigger_segfault.so), in its step()
// (or "... outside any plugin call"), remove this process's temporary output
// files (OutputFile's PATH.partial.<pid>, and only names of that form), and
// end the process with the same signal: the handler that was there before
// (the default action: death by the signal and a core dump if enabled; a
// sanitizer's report in a sanitizer build) runs next. Only async-signal-safe
// calls are made in the handler (write, unlink, sigaction, raise).
#pragma once

namespace recoil {

// The line the crash handler writes while a plugin call runs on this thread:
// a NUL-terminated text that outlives the call (the PluginInstance owns it).
class PluginCallMarker {
 public:
  explicit PluginCallMarker(const char* crash_line) noexcept;
  ~PluginCallMarker();
  PluginCallMarker(const PluginCallMarker&) = delete;
  PluginCallMarker& operator=(const PluginCallMarker&) = delete;

 private:
  const char* previous_;
};

// Installs the SIGSEGV, SIGBUS, SIGILL and SIGFPE handlers (once per process).
void report_plugin_crashes();

}  // namespace recoil
