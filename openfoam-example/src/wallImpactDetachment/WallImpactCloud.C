#include "WallImpactCloud.H"

template<class CloudType>
Foam::scalar Foam::WallImpactCloud<CloudType>::readApiLoad0
(
    const dictionary& subModels
)
{
    const dictionary* dict = subModels.findDict("wallImpactDetachmentCoeffs");
    if (!dict)
    {
        Info<< "    WallImpactCloud: no wallImpactDetachmentCoeffs, new "
            << "carriers get no API" << nl;
        return 0;
    }
    const scalar load = dict->get<scalar>("apiLoad");
    if (!(load >= 0))
    {
        FatalIOErrorInFunction(*dict)
            << "apiLoad (API mass per carrier, kg) must be >= 0, got " << load
            << exit(FatalIOError);
    }
    return load;
}


template<class CloudType>
Foam::WallImpactCloud<CloudType>::WallImpactCloud
(
    const word& cloudName,
    const volScalarField& rho,
    const volVectorField& U,
    const volScalarField& mu,
    const dimensionedVector& g,
    bool readFields
)
:
    CloudType(cloudName, rho, U, mu, g, readFields),
    wallImpactCloud(),
    apiLoad0_(readApiLoad0(this->subModelProperties())),
    injectedLoad_(0),
    injectedCarriers_(0),
    pending_(nullptr)
{}


template<class CloudType>
Foam::WallImpactCloud<CloudType>::WallImpactCloud
(
    WallImpactCloud<CloudType>& c,
    const word& name
)
:
    CloudType(c, name),
    wallImpactCloud(),
    apiLoad0_(c.apiLoad0_),
    injectedLoad_(0),
    injectedCarriers_(0),
    pending_(nullptr)
{}


template<class CloudType>
Foam::WallImpactCloud<CloudType>::WallImpactCloud
(
    const fvMesh& mesh,
    const word& name,
    const WallImpactCloud<CloudType>& c
)
:
    CloudType(mesh, name, c),
    wallImpactCloud(),
    apiLoad0_(c.apiLoad0_),
    injectedLoad_(0),
    injectedCarriers_(0),
    pending_(nullptr)
{}


template<class CloudType>
void Foam::WallImpactCloud<CloudType>::takeInjected
(
    scalar& load,
    scalar& carriers
)
{
    load = injectedLoad_;
    carriers = injectedCarriers_;
    injectedLoad_ = 0;
    injectedCarriers_ = 0;
}


template<class CloudType>
void Foam::WallImpactCloud<CloudType>::checkParcelProperties
(
    parcelType& parcel,
    const scalar lagrangianDt,
    const bool fullyDescribed
)
{
    CloudType::checkParcelProperties(parcel, lagrangianDt, fullyDescribed);
    parcel.apiLoad() = apiLoad0_;
    pending_ = &parcel;
}


template<class CloudType>
void Foam::WallImpactCloud<CloudType>::countInjected(const parcelType& p)
{
    injectedLoad_ += p.nParticle()*apiLoad0_;
    injectedCarriers_ += p.nParticle();
    pending_ = nullptr;
}


template<class CloudType>
void Foam::WallImpactCloud<CloudType>::removing(const void* p)
{
    if (pending_ && p == static_cast<const void*>(pending_))
    {
        countInjected(*pending_);
    }
}


template<class CloudType>
void Foam::WallImpactCloud<CloudType>::addParticle(parcelType* pPtr)
{
    if (pPtr == pending_)
    {
        countInjected(*pPtr);
    }
    CloudType::addParticle(pPtr);
}


template<class CloudType>
void Foam::WallImpactCloud<CloudType>::evolve()
{
    if (this->solution().canEvolve())
    {
        typename parcelType::trackingData td(*this);
        this->solve(*this, td);
    }
}
