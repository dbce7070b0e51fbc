/* The device's two ceilings, for placing the ICP kernel on a roofline (bench/roofline_bench.cpp):
 *   peak_mad:    fp32 multiply-adds, 8 independent float8 chains a work-item (enough to fill the
 *                pipelines of a CPU core's vector units or a GPU's lanes), 2 flops each;
 *   stream_read: a large buffer read once, each work-group a contiguous block that its work-items
 *                interleave (a core streams its block on a CPU, loads coalesce on a GPU). */

__kernel void peak_mad(__global float* out, const int iterations) {
  const float g = (float)get_global_id(0) * 1e-9f;
  const float8 m = (float8)(0.9999999f);
  const float8 k = (float8)(1e-7f);
  float8 a0 = (float8)(g), a1 = a0 + 0.1f, a2 = a0 + 0.2f, a3 = a0 + 0.3f;
  float8 a4 = a0 + 0.4f, a5 = a0 + 0.5f, a6 = a0 + 0.6f, a7 = a0 + 0.7f;
  for (int i = 0; i < iterations; ++i) {
    a0 = mad(a0, m, k);
    a1 = mad(a1, m, k);
    a2 = mad(a2, m, k);
    a3 = mad(a3, m, k);
    a4 = mad(a4, m, k);
    a5 = mad(a5, m, k);
    a6 = mad(a6, m, k);
    a7 = mad(a7, m, k);
  }
  const float8 s = ((a0 + a1) + (a2 + a3)) + ((a4 + a5) + (a6 + a7));
  out[get_global_id(0)] = ((s.s0 + s.s1) + (s.s2 + s.s3)) + ((s.s4 + s.s5) + (s.s6 + s.s7));
}

__kernel void stream_read(__global const float4* in, const uint per_group, __global float* out) {
  const uint width = get_local_size(0);
  const uint lid = get_local_id(0);
  __global const float4* block = in + (size_t)get_group_id(0) * per_group;
  float4 s = (float4)(0.0f);
  for (uint i = lid; i < per_group; i += width) s += block[i];
  out[get_global_id(0)] = (s.x + s.y) + (s.z + s.w);
}
