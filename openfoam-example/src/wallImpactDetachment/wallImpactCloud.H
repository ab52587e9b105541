/*---------------------------------------------------------------------------*\
    wallImpactCloud: the non-template face of WallImpactCloud (as
    kinematicCloud is of KinematicCloud), for the wallImpactDetachment model,
    whose template argument is the underlying KinematicCloud.
\*---------------------------------------------------------------------------*/

#ifndef wallImpactCloud_H
#define wallImpactCloud_H

#include "scalar.H"

namespace Foam
{

class wallImpactCloud
{
public:

    virtual ~wallImpactCloud() = default;

    //- API load given to a new carrier of diameter d [m]: k d^2 [kg]
    //  (constant coverage, Eq. 8), k from the coefficient dictionary
    virtual scalar apiLoad0(const scalar d) const = 0;

    //- k of apiLoad0: full load over the diameter squared [kg/m^2]
    virtual scalar apiLoadPerD2() const = 0;

    //- API [kg] and carriers injected on this rank since the last call
    virtual void takeInjected(scalar& load, scalar& carriers) = 0;

    //- The patch interaction model removes parcel p (outlet); if p is the
    //  parcel being injected (still in its first move, not yet added), its
    //  injection is counted now, as addParticle will not see it
    virtual void removing(const void* p) = 0;
};

} // End namespace Foam

#endif
