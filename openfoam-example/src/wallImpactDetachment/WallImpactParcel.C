#include "WallImpactParcel.H"

template<class ParcelType>
Foam::WallImpactParcel<ParcelType>::WallImpactParcel
(
    const WallImpactParcel<ParcelType>& p
)
:
    ParcelType(p),
    apiLoad_(p.apiLoad_),
    apiHistory_(p.apiHistory_)
{}


template<class ParcelType>
Foam::WallImpactParcel<ParcelType>::WallImpactParcel
(
    const WallImpactParcel<ParcelType>& p,
    const polyMesh& mesh
)
:
    ParcelType(p, mesh),
    apiLoad_(p.apiLoad_),
    apiHistory_(p.apiHistory_)
{}


#include "WallImpactParcelIO.C"
