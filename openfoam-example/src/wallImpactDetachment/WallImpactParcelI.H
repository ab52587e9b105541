template<class ParcelType>
inline Foam::WallImpactParcel<ParcelType>::WallImpactParcel
(
    const polyMesh& mesh,
    const barycentric& coordinates,
    const label celli,
    const label tetFacei,
    const label tetPti
)
:
    ParcelType(mesh, coordinates, celli, tetFacei, tetPti),
    apiLoad_(0),
    apiHistory_(0)
{}


template<class ParcelType>
inline Foam::WallImpactParcel<ParcelType>::WallImpactParcel
(
    const polyMesh& mesh,
    const vector& position,
    const label celli
)
:
    ParcelType(mesh, position, celli),
    apiLoad_(0),
    apiHistory_(0)
{}


template<class ParcelType>
inline Foam::scalar Foam::WallImpactParcel<ParcelType>::apiLoad() const
{
    return apiLoad_;
}


template<class ParcelType>
inline Foam::scalar& Foam::WallImpactParcel<ParcelType>::apiLoad()
{
    return apiLoad_;
}


template<class ParcelType>
inline Foam::scalar Foam::WallImpactParcel<ParcelType>::apiHistory() const
{
    return apiHistory_;
}


template<class ParcelType>
inline Foam::scalar& Foam::WallImpactParcel<ParcelType>::apiHistory()
{
    return apiHistory_;
}
