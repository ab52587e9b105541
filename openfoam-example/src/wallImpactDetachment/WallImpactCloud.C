#include "WallImpactCloud.H"
#include "mathematicalConstants.H"

template<class CloudType>
Foam::scalar Foam::WallImpactCloud<CloudType>::readLoadPerD2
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
    // Exactly one of the two forms: a bare per-carrier load would give
    // every carrier the same load whatever its size
    const bool surface = dict->found("apiSurfaceLoading");
    const bool hasLoad = dict->found("apiLoad");
    const bool hasDRef = dict->found("apiLoadDiameter");
    if (surface == (hasLoad || hasDRef) || hasLoad != hasDRef)
    {
        FatalIOErrorInFunction(*dict)
            << "give the carriers' API load either as 'apiSurfaceLoading "
            << "<kg/m^2>;' (per carrier: pi d^2 times it) or as 'apiLoad "
            << "<kg>; apiLoadDiameter <m>;' (the load of a carrier of that "
            << "diameter, scaled with (d/apiLoadDiameter)^2); found "
            << (surface ? "apiSurfaceLoading " : "")
            << (hasLoad ? "apiLoad " : "")
            << (hasDRef ? "apiLoadDiameter" : "")
            << (surface || hasLoad || hasDRef ? "" : "none of them")
            << exit(FatalIOError);
    }
    scalar k = 0;
    if (surface)
    {
        const scalar s = dict->get<scalar>("apiSurfaceLoading");
        if (!(s >= 0))
        {
            FatalIOErrorInFunction(*dict)
                << "apiSurfaceLoading (kg/m^2) must be >= 0, got " << s
                << exit(FatalIOError);
        }
        k = constant::mathematical::pi*s;
    }
    else
    {
        const scalar load = dict->get<scalar>("apiLoad");
        const scalar dRef = dict->get<scalar>("apiLoadDiameter");
        if (!(load >= 0) || !(dRef > 0))
        {
            FatalIOErrorInFunction(*dict)
                << "apiLoad (kg per carrier) must be >= 0 and "
                << "apiLoadDiameter (m) > 0, got " << load << ", " << dRef
                << exit(FatalIOError);
        }
        k = load/(dRef*dRef);
    }
    Info<< "    WallImpactCloud: API load per carrier " << k
        << " kg/m^2 x d^2 (" << (k*1e-4)*1e-4 << " kg at d = 100 um)" << nl;
    return k;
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
    k_(readLoadPerD2(this->subModelProperties())),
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
    k_(c.k_),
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
    k_(c.k_),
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
    parcel.apiLoad() = apiLoad0(parcel.d());
    parcel.apiHistory() = 0;    // a fresh carrier (WiQuery.history)
    pending_ = &parcel;
}


template<class CloudType>
void Foam::WallImpactCloud<CloudType>::countInjected(const parcelType& p)
{
    injectedLoad_ += p.nParticle()*apiLoad0(p.d());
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
