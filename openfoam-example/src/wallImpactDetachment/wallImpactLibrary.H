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

//- The Weibull model from a fit file of 'wallimpact-dem fit' (FatalError on failure)
modelPtr weibull(const fileName& path, const word& kind);

//- A model from a table file; FatalError with the library's message
modelPtr fromTable(const fileName& path, const word& kind);

//- What one impact gives (impact())
struct impactResult
{
    WiImpact frame;             // speed, angle, spins, frame axes
    scalar fraction = 0;        // detached fraction of the API on it now
    scalar deposited = 0;       // part of it deposited on the wall
    scalar remainingAfter = 1;  // remaining fraction of the full load after
    scalar historyAfter = 0;    // the carrier's history state after
    bool clamped = false;       // an input (or remaining) clamped to the axes
    bool diameterOutside = false;   // the carrier's diameter is outside the
                                    // model's range (answered at its end)

    // Only with rebound: the library's (DEM) rebound in world coordinates
    vector U = Zero;            // velocity after, relative to the wall [m/s]
    vector omega = Zero;        // angular velocity after [rad/s]
};

//- Whether wi_rebound answers for this model (a format-2 table with
//  rebound grids); false for the closed form and tables without them.
//  FatalError on any other failure of the probe.
bool hasRebound(const WiModel* model);

//- One impact of a carrier that still holds 'remaining' (in [0, 1]) of its
//  full API load: frame from the tracker's vectors, then one wi_evaluate
//  (fraction, the part of it deposited on the wall, the remaining load
//  after) and, with 'rebound', the carrier's velocity and angular velocity
//  after the impact (wi_result_to_world). 'carrierDiameter' is the
//  carrier's diameter [m], or 0 for the model's own carrier. The library
//  answers a diameter outside the model's range at the nearest end of it
//  (a model made for one carrier: at its own) with WI_CLAMPED, as it does
//  for any other input; a second query with in-range impact inputs (1 m/s,
//  0.5 rad, no spin, full load) tells whether the diameter was the one
//  clamped (out.diameterOutside).
//  'rebound' needs a model with rebound data (withRebound =
//  hasRebound(model)). FatalError (with the library's message and the
//  inputs) on any error; WI_CLAMPED sets out.clamped.
void impact
(
    const WiModel* model,
    const bool withRebound,     // hasRebound(model)
    const bool rebound,         // also compute the DEM rebound
    const vector& Urel,         // carrier velocity relative to the wall
    const vector& omega,        // carrier angular velocity
    const vector& nw,           // OpenFOAM's outward patch normal
    const scalar remaining,     // remaining API fraction of the full load
    const scalar carrierDiameter,   // [m]; 0 = the model's own carrier
    const scalar history,       // the carrier's history state (0 when fresh)
    impactResult& out
);

//- The library's description of a model
std::string describe(const WiModel* model);

} // End namespace wallImpact
} // End namespace Foam

#endif
