// Linked into every binary of the ThreadSanitizer build (FLOCKMAP_SANITIZE=thread) only.
//
// The TSan runtime of gcc 12 has no interceptor for pthread_mutex_clocklock (glibc 2.30), which
// libstdc++ calls for try_lock_until / try_lock_for of std::timed_mutex and
// std::recursive_timed_mutex on the steady clock (llvm/llvm-project#62623). Fast DDS takes its
// RecursiveTimedMutex that way, so TSan never saw those locks taken: it reported every unlock of
// one as "unlock of an unlocked mutex" and lost the synchronisation they give, which can only
// produce false reports. This stands in for the missing interceptor: it calls glibc's function
// and tells TSan about the lock exactly as TSan's own pthread_mutex_timedlock interceptor does
// (a try-lock: no lock-order edge for the attempt; acquired only if it succeeded).
#include <dlfcn.h>
#include <pthread.h>
#include <sanitizer/tsan_interface.h>
#include <time.h>

extern "C" int pthread_mutex_clocklock(pthread_mutex_t* m, clockid_t clock,
                                       const struct timespec* deadline) {
  using Real = int (*)(pthread_mutex_t*, clockid_t, const struct timespec*);
  static const Real real = reinterpret_cast<Real>(dlsym(RTLD_NEXT, "pthread_mutex_clocklock"));
  __tsan_mutex_pre_lock(m, __tsan_mutex_try_lock);
  const int rc = real(m, clock, deadline);
  __tsan_mutex_post_lock(
      m, rc == 0 ? __tsan_mutex_try_lock : __tsan_mutex_try_lock | __tsan_mutex_try_lock_failed, 0);
  return rc;
}
