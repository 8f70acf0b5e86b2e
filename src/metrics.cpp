// placeholder, being written
#include "gltflod.h"
namespace gltflod {
SurfaceDeviation compareSurfaces(const MeshView&, const MeshView&, const MetricOptions&) { return {}; }
}
