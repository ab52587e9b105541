// The collision models work on the colliding layer of the cloud
// (CollisionModel<collidingCloudType>, PairModel and WallModel of it), so
// their tables are made for CollidingCloud<...> itself, not for the
// WallImpactCloud on top; for basicKinematicCollidingCloud the two coincide.
#include "basicWallImpactCloud.H"
#include "makeParcelCollisionModels.H"

namespace Foam
{
    typedef basicWallImpactCloud::cloudType basicWallImpactCollidingCloud;
}

makeParcelCollisionModels(basicWallImpactCollidingCloud);
