/* LD_PRELOAD shim of the crash-and-resume test: rename(2) onto a path ending in ".checkpoint"
 * sleeps 50 ms first, so that a random SIGKILL often lands while a new checkpoint is complete in
 * its temporary file but not yet in place, the moment a non-atomic writer would leave a
 * half-written checkpoint. Other renames pass straight through. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <string.h>
#include <time.h>

int rename(const char* from, const char* to) {
  static int (*real_rename)(const char*, const char*) = 0;
  static const char suffix[] = ".checkpoint";
  const size_t n = strlen(to), k = sizeof suffix - 1;
  if (!real_rename) *(void**)&real_rename = dlsym(RTLD_NEXT, "rename");
  if (n >= k && strcmp(to + n - k, suffix) == 0) {
    const struct timespec pause = {0, 50000000};
    nanosleep(&pause, 0);
  }
  return real_rename(from, to);
}
