/*---------------------------------------------------------------------------*\
    WallImpactCloud: a cloud layer for WallImpactParcel.  It gives every new
    parcel its API load at injection (checkParcelProperties, the hook through
    which ReactingCloud sets a new parcel's composition) and counts the API
    injected (addParticle, through which the injection models add a parcel
    that survived its first move).

    The load of a carrier follows its size at constant coverage (Eq. 8):
    k d^2, with k from the wallImpactDetachmentCoeffs dictionary in
    subModels, given either as a surface loading [kg/m^2] or as a load at a
    reference diameter:

        apiSurfaceLoading 4.77e-4;              // k = pi*apiSurfaceLoading
        apiLoad 1.5e-11; apiLoadDiameter 100e-6;    // k = apiLoad/d_ref^2

    (k = 0 when the dictionary is absent, e.g. a run with another patch
    interaction model).

    Licence: GPL-3.0-or-later (includes OpenFOAM).
\*---------------------------------------------------------------------------*/

#ifndef WallImpactCloud_H
#define WallImpactCloud_H

#include "wallImpactCloud.H"
#include "volFieldsFwd.H"
#include "dimensionedVector.H"

namespace Foam
{

template<class CloudType>
class WallImpactCloud
:
    public CloudType,
    public wallImpactCloud
{
public:

    typedef CloudType cloudType;

    typedef typename CloudType::particleType parcelType;

    typedef WallImpactCloud<CloudType> wallImpactCloudType;


private:

    //- Full load over the diameter squared [kg/m^2]
    scalar k_;

    //- Since the last takeInjected(), this rank
    scalar injectedLoad_;
    scalar injectedCarriers_;

    //- The parcel between checkParcelProperties and addParticle
    const parcelType* pending_;

    void countInjected(const parcelType& p);

    static scalar readLoadPerD2(const dictionary& subModels);


public:

    WallImpactCloud(const WallImpactCloud&) = delete;
    void operator=(const WallImpactCloud&) = delete;

    WallImpactCloud
    (
        const word& cloudName,
        const volScalarField& rho,
        const volVectorField& U,
        const volScalarField& mu,
        const dimensionedVector& g,
        bool readFields = true
    );

    WallImpactCloud(WallImpactCloud<CloudType>& c, const word& name);

    WallImpactCloud
    (
        const fvMesh& mesh,
        const word& name,
        const WallImpactCloud<CloudType>& c
    );

    virtual autoPtr<Cloud<parcelType>> clone(const word& name)
    {
        return autoPtr<Cloud<parcelType>>(new WallImpactCloud(*this, name));
    }

    virtual autoPtr<Cloud<parcelType>> cloneBare(const word& name) const
    {
        return autoPtr<Cloud<parcelType>>
        (
            new WallImpactCloud(this->mesh(), name, *this)
        );
    }

    virtual ~WallImpactCloud() = default;


    // Member Functions

        virtual scalar apiLoad0(const scalar d) const
        {
            return (k_*d)*d;
        }

        virtual scalar apiLoadPerD2() const
        {
            return k_;
        }

        virtual void takeInjected(scalar& load, scalar& carriers);

        virtual void removing(const void* p);

        //- A new parcel: the base checks, then its full load for its d
        void checkParcelProperties
        (
            parcelType& parcel,
            const scalar lagrangianDt,
            const bool fullyDescribed
        );

        //- Counts the full load of an injected parcel (nParticle is set by
        //  now; InjectionModel::inject calls this through the track cloud
        //  type, after the parcel's first move, which may have hit a wall)
        void addParticle(parcelType* pPtr);

        //- Motion after injection: no parcel is pending any more (one that
        //  was deleted in its first move must not match a later address)
        template<class TrackCloudType>
        void motion
        (
            TrackCloudType& cloud,
            typename parcelType::trackingData& td
        )
        {
            pending_ = nullptr;
            CloudType::motion(cloud, td);
        }

        //- Evolve with this cloud as the track cloud type, so that the
        //  injection models call the two functions above
        void evolve();
};

} // End namespace Foam

#ifdef NoRepository
    #include "WallImpactCloud.C"
#endif

#endif
