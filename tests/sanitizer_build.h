#pragma once

// Which sanitizer the tests are built with: gcc spells it __SANITIZE_ADDRESS__ /
// __SANITIZE_THREAD__, clang __has_feature(address_sanitizer) / __has_feature(thread_sanitizer).
// Macros (0 or 1), so that code can also be left out with #if.

#if defined(__has_feature)
#define UAMP_TEST_HAS_FEATURE(x) __has_feature(x)
#else
#define UAMP_TEST_HAS_FEATURE(x) 0
#endif

#if defined(__SANITIZE_ADDRESS__) || UAMP_TEST_HAS_FEATURE(address_sanitizer)
#define UAMP_TEST_ASAN 1
#else
#define UAMP_TEST_ASAN 0
#endif

#if defined(__SANITIZE_THREAD__) || UAMP_TEST_HAS_FEATURE(thread_sanitizer)
#define UAMP_TEST_TSAN 1
#else
#define UAMP_TEST_TSAN 0
#endif

#undef UAMP_TEST_HAS_FEATURE
