#pragma once
/// \file
/// Programming-error checks (STYLE rule 18). Users may define `MOTH_ASSERT(cond, msg)` before
/// including any moth header to route failed assertions into their own handler, as Eigen's
/// `eigen_assert` allows. By default it is active unless `NDEBUG` is defined, and aborts with the
/// file, line, condition and message.

#ifndef MOTH_ASSERT
#ifdef NDEBUG
#define MOTH_ASSERT(cond, msg) ((void)0)
#else
#include <cstdio>
#include <cstdlib>
#define MOTH_ASSERT(cond, msg)                                                                  \
  ((cond) ? (void)0                                                                             \
          : (std::fprintf(stderr, "%s:%d: moth assertion `%s` failed: %s\n", __FILE__, __LINE__, \
                          #cond, msg),                                                          \
             std::abort()))
#endif
#endif
