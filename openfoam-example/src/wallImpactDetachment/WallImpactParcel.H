/*---------------------------------------------------------------------------*\
    WallImpactParcel: a parcel layer that carries the drug (API) load of its
    carriers, the way ReactingParcel carries its mass fractions.  The load is
    parcel state: written at every write time as the lagrangian field
    'apiLoad', read back on restart, sent with the parcel to another
    processor, decomposed and reconstructed with the other parcel fields.

    apiLoad_ is per carrier [kg], as KinematicParcel's mass() is per
    particle: a parcel of nParticle carriers holds nParticle*apiLoad.

    apiHistory_ is the library's impact-history state of each carrier
    (WiQuery.history, opaque: 0 for a fresh carrier, then the last
    WiResult.history_after), field 'apiHistory', handled as apiLoad. No
    model returns a non-zero history yet.

    Licence: GPL-3.0-or-later (includes OpenFOAM).
\*---------------------------------------------------------------------------*/

#ifndef WallImpactParcel_H
#define WallImpactParcel_H

#include "particle.H"
#include "IOstream.H"
#include "autoPtr.H"

namespace Foam
{

template<class ParcelType>
class WallImpactParcel;

template<class ParcelType>
Ostream& operator<<(Ostream&, const WallImpactParcel<ParcelType>&);


template<class ParcelType>
class WallImpactParcel
:
    public ParcelType
{
public:

    //- Size in bytes of the fields written in binary
    static const std::size_t sizeofFields;

    typedef typename ParcelType::trackingData trackingData;


protected:

    //- API (drug) still on each carrier of this parcel [kg]
    scalar apiLoad_;

    //- The model's impact-history state of each carrier (WiQuery.history:
    //  0 for a fresh carrier, then the last WiResult.history_after)
    scalar apiHistory_;


public:

    TypeName("WallImpactParcel");

    AddToPropertyList(ParcelType, " apiLoad apiHistory");


    // Constructors

        //- From mesh, coordinates and topology; load 0 until the cloud sets it
        inline WallImpactParcel
        (
            const polyMesh& mesh,
            const barycentric& coordinates,
            const label celli,
            const label tetFacei,
            const label tetPti
        );

        //- From a position (injection); the cloud sets the load
        //  (WallImpactCloud::checkParcelProperties)
        inline WallImpactParcel
        (
            const polyMesh& mesh,
            const vector& position,
            const label celli
        );

        //- From Istream (restart, processor transfer)
        WallImpactParcel
        (
            const polyMesh& mesh,
            Istream& is,
            bool readFields = true,
            bool newFormat = true
        );

        WallImpactParcel(const WallImpactParcel& p);

        WallImpactParcel(const WallImpactParcel& p, const polyMesh& mesh);

        virtual autoPtr<particle> clone() const
        {
            return autoPtr<particle>(new WallImpactParcel(*this));
        }

        virtual autoPtr<particle> clone(const polyMesh& mesh) const
        {
            return autoPtr<particle>(new WallImpactParcel(*this, mesh));
        }

        class iNew
        {
            const polyMesh& mesh_;

        public:

            iNew(const polyMesh& mesh)
            :
                mesh_(mesh)
            {}

            autoPtr<WallImpactParcel<ParcelType>> operator()(Istream& is) const
            {
                return autoPtr<WallImpactParcel<ParcelType>>
                (
                    new WallImpactParcel<ParcelType>(mesh_, is, true)
                );
            }
        };


    // Member Functions

        //- API on each carrier [kg]
        inline scalar apiLoad() const;

        inline scalar& apiLoad();

        //- Impact-history state of each carrier (opaque, the library's)
        inline scalar apiHistory() const;

        inline scalar& apiHistory();


        // I-O

            template<class CloudType>
            static void readFields(CloudType& c);

            template<class CloudType>
            static void writeFields(const CloudType& c);

            void writeProperties
            (
                Ostream& os,
                const wordRes& filters,
                const word& delim,
                const bool namesOnly = false
            ) const;

            template<class CloudType>
            static void readObjects(CloudType& c, const objectRegistry& obr);

            template<class CloudType>
            static void writeObjects(const CloudType& c, objectRegistry& obr);


    friend Ostream& operator<< <ParcelType>
    (
        Ostream&,
        const WallImpactParcel<ParcelType>&
    );
};

} // End namespace Foam

#include "WallImpactParcelI.H"

#ifdef NoRepository
    #include "WallImpactParcel.C"
#endif

#endif
