/*---------------------------------------------------------------------------*\
    Thin, non-template C++ side of the wallimpact C ABI: owning handles and
    the floating-point guard.  OpenFOAM traps FE_INVALID/FE_DIVBYZERO/
    FE_OVERFLOW (FOAM_SIGFPE); whatever the library's arithmetic raises
    internally must not kill the solver, so every call runs between
    feholdexcept and fesetenv (which also restores OpenFOAM's trap mask).
\*---------------------------------------------------------------------------*/

#ifndef wallImpactLibrary_H
#define wallImpactLibrary_H

#include "fileName.H"
#include "vector.H"

#include <memory>
#include <string>

extern "C"
{
    #include "wallimpact.h"
}

namespace Foam
{
namespace wallImpact
{

typedef std::shared_ptr<WiModel> modelPtr;

//- The library's closed-form model; FatalError on failure
modelPtr closedForm();

//- A model from a table file; FatalError with the library's message
modelPtr fromTable(const fileName& path, const word& kind);

//- One impact: frame from the tracker's vectors, then the detachment
//  (fraction and the part of it that deposits on the wall; tables of a
//  sticky wall have one, the closed form has none).
//  Returns true when an input was clamped to the model's range.
//  FatalError (with the library's message and the inputs) on any error.
bool detach
(
    const WiModel* model,
    const vector& Urel,         // carrier velocity relative to the wall
    const vector& omega,        // carrier angular velocity
    const vector& nw,           // OpenFOAM's outward patch normal
    WiImpact& impact,           // out: speed, angle, spins
    scalar& fraction,           // out: detached fraction in [0, 1]
    scalar& deposited           // out: part of it deposited on the wall
);

//- The library's description of a model
std::string describe(const WiModel* model);

} // End namespace wallImpact
} // End namespace Foam

#endif
