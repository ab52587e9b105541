#include "basicWallImpactParcel.H"
#include "Cloud.H"

namespace Foam
{
    defineTemplateTypeNameAndDebug(basicWallImpactParcel, 0);
    defineTemplateTypeNameAndDebug(Cloud<basicWallImpactParcel>, 0);
}
