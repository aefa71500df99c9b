#include "clipping.h"

namespace lumen {

int clip_polygon_homogeneous(const ClipVertex* in, int n, ClipVertex* out) {
  ClipVertex buf[2][kMaxClippedVertices + 6];
  for (int i = 0; i < n; ++i) buf[0][i] = in[i];
  int cur = 0;
  for (int k = 0; k < 6 && n > 0; ++k) {
    const ClipVertex* src = buf[cur];
    ClipVertex* dst = buf[cur ^ 1];
    int m = 0;
    for (int i = 0; i < n; ++i) {
      const ClipVertex& a = src[i];
      const ClipVertex& b = src[(i + 1) % n];
      float da = plane_value(a.clip, k), db = plane_value(b.clip, k);
      if (da >= 0.0f) dst[m++] = a;
      if ((da >= 0.0f) != (db >= 0.0f)) {
        // The edge crosses the plane at t where da + t (db - da) = 0; computed from the inside
        // end so that the same edge gives the same point in both neighbouring triangles.
        bool a_in = da >= 0.0f;
        const ClipVertex& p = a_in ? a : b;
        const ClipVertex& q = a_in ? b : a;
        float dp = a_in ? da : db, dq = a_in ? db : da;
        float t = dp / (dp - dq);
        dst[m++] = {p.clip + t * (q.clip - p.clip), p.bary + t * (q.bary - p.bary)};
      }
    }
    n = m;
    cur ^= 1;
  }
  for (int i = 0; i < n; ++i) out[i] = buf[cur][i];
  return n;
}

}  // namespace lumen
