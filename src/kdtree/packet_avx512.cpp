// The sixteen-lane packet walks (packet_lanes.h with SHEER_LANES 16), compiled for AVX-512 by a target
// pragma around them alone: the headers before it keep the default target, so no function this
// unit shares with others needs AVX-512. packet.cpp calls them only where the CPU has it.
#include "kdtree/packet.h"

#if defined(__SSE2__) && (defined(__x86_64__) || defined(__i386__)) && defined(__GNUC__)
#include <immintrin.h>

#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx512f,avx512dq"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx512f,avx512dq")
#endif

#define SHEER_LANES 16
#include "kdtree/packet_lanes.h"
#undef SHEER_LANES

#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif

#endif
