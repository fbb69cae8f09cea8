// The eight-lane packet walks: packet_lanes.h with SHEER_LANES 8, compiled for AVX2
// by the target pragma there; packet.cpp calls them only where the CPU has it.
#include "kdtree/packet.h"

#if defined(__SSE2__) && (defined(__x86_64__) || defined(__i386__)) && defined(__GNUC__)
#include <immintrin.h>

#define SHEER_LANES 8
#include "kdtree/packet_lanes.h"
#undef SHEER_LANES

#endif
