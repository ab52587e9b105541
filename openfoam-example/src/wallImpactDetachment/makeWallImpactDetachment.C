// Registers wallImpactDetachment for the cloud of icoUncoupledKinematicParcelFoam.
// Only the Type macro: the selection table itself lives in
// liblagrangianIntermediate (makePatchInteractionModel would define a second one).
#include "basicKinematicCollidingCloud.H"
#include "WallImpactDetachment.H"

makePatchInteractionModelType(WallImpactDetachment, basicKinematicCollidingCloud);
