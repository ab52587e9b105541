#include "WallImpactParcel.H"
#include "IOstreams.H"
#include "IOField.H"
#include "cloud.H"

template<class ParcelType>
Foam::string Foam::WallImpactParcel<ParcelType>::propertyList_ =
    Foam::WallImpactParcel<ParcelType>::propertyList();

template<class ParcelType>
const std::size_t Foam::WallImpactParcel<ParcelType>::sizeofFields
(
    sizeof(scalar)      // each of apiLoad_, apiHistory_ (read one by one)
);


template<class ParcelType>
Foam::WallImpactParcel<ParcelType>::WallImpactParcel
(
    const polyMesh& mesh,
    Istream& is,
    bool readFields,
    bool newFormat
)
:
    ParcelType(mesh, is, readFields, newFormat),
    apiLoad_(0),
    apiHistory_(0)
{
    if (readFields)
    {
        if (is.format() == IOstream::ASCII)
        {
            is >> apiLoad_ >> apiHistory_;
        }
        else if (!is.checkScalarSize<>())
        {
            // Non-native scalar size
            is.beginRawRead();
            readRawScalar(is, &apiLoad_);
            readRawScalar(is, &apiHistory_);
            is.endRawRead();
        }
        else
        {
            is.read(reinterpret_cast<char*>(&apiLoad_), sizeofFields);
            is.read(reinterpret_cast<char*>(&apiHistory_), sizeofFields);
        }
    }

    is.check(FUNCTION_NAME);
}


template<class ParcelType>
template<class CloudType>
void Foam::WallImpactParcel<ParcelType>::readFields(CloudType& c)
{
    const bool valid = c.size();

    ParcelType::readFields(c);

    // MUST_READ: a restart without the loads would silently refill them
    IOField<scalar> apiLoad
    (
        c.fieldIOobject("apiLoad", IOobject::MUST_READ),
        valid
    );
    c.checkFieldIOobject(c, apiLoad);
    IOField<scalar> apiHistory
    (
        c.fieldIOobject("apiHistory", IOobject::MUST_READ),
        valid
    );
    c.checkFieldIOobject(c, apiHistory);

    label i = 0;
    for (WallImpactParcel<ParcelType>& p : c)
    {
        p.apiLoad_ = apiLoad[i];
        p.apiHistory_ = apiHistory[i];
        ++i;
    }
}


template<class ParcelType>
template<class CloudType>
void Foam::WallImpactParcel<ParcelType>::writeFields(const CloudType& c)
{
    ParcelType::writeFields(c);

    const label np = c.size();
    const bool valid = np;

    IOField<scalar> apiLoad(c.fieldIOobject("apiLoad", IOobject::NO_READ), np);
    IOField<scalar> apiHistory
    (
        c.fieldIOobject("apiHistory", IOobject::NO_READ), np
    );

    label i = 0;
    for (const WallImpactParcel<ParcelType>& p : c)
    {
        apiLoad[i] = p.apiLoad_;
        apiHistory[i] = p.apiHistory_;
        ++i;
    }

    apiLoad.write(valid);
    apiHistory.write(valid);
}


template<class ParcelType>
void Foam::WallImpactParcel<ParcelType>::writeProperties
(
    Ostream& os,
    const wordRes& filters,
    const word& delim,
    const bool namesOnly
) const
{
    ParcelType::writeProperties(os, filters, delim, namesOnly);

    ParcelType::writeProperty(os, "apiLoad", apiLoad_, namesOnly, delim, filters);
    ParcelType::writeProperty
    (
        os, "apiHistory", apiHistory_, namesOnly, delim, filters
    );
}


template<class ParcelType>
template<class CloudType>
void Foam::WallImpactParcel<ParcelType>::readObjects
(
    CloudType& c,
    const objectRegistry& obr
)
{
    ParcelType::readObjects(c, obr);

    if (!c.size()) return;

    const auto& apiLoad = cloud::lookupIOField<scalar>("apiLoad", obr);
    const auto& apiHistory = cloud::lookupIOField<scalar>("apiHistory", obr);

    label i = 0;
    for (WallImpactParcel<ParcelType>& p : c)
    {
        p.apiLoad_ = apiLoad[i];
        p.apiHistory_ = apiHistory[i];
        ++i;
    }
}


template<class ParcelType>
template<class CloudType>
void Foam::WallImpactParcel<ParcelType>::writeObjects
(
    const CloudType& c,
    objectRegistry& obr
)
{
    ParcelType::writeObjects(c, obr);

    const label np = c.size();

    auto& apiLoad = cloud::createIOField<scalar>("apiLoad", np, obr);
    auto& apiHistory = cloud::createIOField<scalar>("apiHistory", np, obr);

    label i = 0;
    for (const WallImpactParcel<ParcelType>& p : c)
    {
        apiLoad[i] = p.apiLoad_;
        apiHistory[i] = p.apiHistory_;
        ++i;
    }
}


template<class ParcelType>
Foam::Ostream& Foam::operator<<
(
    Ostream& os,
    const WallImpactParcel<ParcelType>& p
)
{
    if (os.format() == IOstream::ASCII)
    {
        os  << static_cast<const ParcelType&>(p)
            << token::SPACE << p.apiLoad_
            << token::SPACE << p.apiHistory_;
    }
    else
    {
        os  << static_cast<const ParcelType&>(p);
        os.write
        (
            reinterpret_cast<const char*>(&p.apiLoad_),
            WallImpactParcel<ParcelType>::sizeofFields
        );
        os.write
        (
            reinterpret_cast<const char*>(&p.apiHistory_),
            WallImpactParcel<ParcelType>::sizeofFields
        );
    }

    os.check(FUNCTION_NAME);
    return os;
}
