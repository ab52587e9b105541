// Registers wallImpactDetachment for the cloud of icoUncoupledWallImpactParcelFoam
// (the selection table is in makeBasicWallImpactParcelSubmodels.C)
#include "basicWallImpactCloud.H"
#include "WallImpactDetachment.H"

makePatchInteractionModelType(WallImpactDetachment, basicWallImpactCloud);
