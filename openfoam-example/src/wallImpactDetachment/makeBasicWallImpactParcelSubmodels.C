// Every sub-model table of the new cloud type, as OpenFOAM instantiates them
// for basicKinematicCollidingCloud (lagrangian/intermediate); the collision
// models are in makeBasicWallImpactParcelCollisionModels.C
#include "basicWallImpactCloud.H"

#include "makeParcelCloudFunctionObjects.H"

#include "makeParcelForces.H"
#include "makeParcelDispersionModels.H"
#include "makeParcelInjectionModels.H"
#include "makeParcelPatchInteractionModels.H"
#include "makeParcelStochasticCollisionModels.H"
#include "makeParcelSurfaceFilmModels.H"

makeParcelCloudFunctionObjects(basicWallImpactCloud);

makeParcelForces(basicWallImpactCloud);
makeParcelDispersionModels(basicWallImpactCloud);
makeParcelInjectionModels(basicWallImpactCloud);
makeParcelPatchInteractionModels(basicWallImpactCloud);
makeParcelStochasticCollisionModels(basicWallImpactCloud);
makeParcelSurfaceFilmModels(basicWallImpactCloud);
