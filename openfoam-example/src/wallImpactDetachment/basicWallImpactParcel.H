// The colliding kinematic parcel of icoUncoupledKinematicParcelFoam with the
// API load on top
#ifndef basicWallImpactParcel_H
#define basicWallImpactParcel_H

#include "contiguous.H"
#include "particle.H"
#include "KinematicParcel.H"
#include "CollidingParcel.H"
#include "WallImpactParcel.H"

namespace Foam
{
    typedef WallImpactParcel<CollidingParcel<KinematicParcel<particle>>>
        basicWallImpactParcel;
}

#endif
