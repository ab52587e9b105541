// The turbulent dispersion models (lagrangian/turbulence) for the new cloud
#include "basicWallImpactCloud.H"
#include "makeParcelTurbulenceDispersionModels.H"

namespace Foam
{
    makeParcelTurbulenceDispersionModels(basicWallImpactCloud);
}
