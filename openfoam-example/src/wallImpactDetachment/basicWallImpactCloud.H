// The cloud of icoUncoupledWallImpactParcelFoam: basicKinematicCollidingCloud
// with WallImpactParcel and the WallImpactCloud layer
#ifndef basicWallImpactCloud_H
#define basicWallImpactCloud_H

#include "Cloud.H"
#include "KinematicCloud.H"
#include "CollidingCloud.H"
#include "WallImpactCloud.H"
#include "basicWallImpactParcel.H"

namespace Foam
{
    typedef WallImpactCloud
    <
        CollidingCloud
        <
            KinematicCloud
            <
                Cloud
                <
                    basicWallImpactParcel
                >
            >
        >
    > basicWallImpactCloud;
}

#endif
