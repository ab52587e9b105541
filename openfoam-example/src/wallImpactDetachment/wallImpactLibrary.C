#include "wallImpactLibrary.H"
#include "error.H"
#include "IOstreams.H"

#include <algorithm>
#include <cfenv>
#include <cmath>

namespace
{

const char* lastError()
{
    const char* msg = wi_last_error();
    return (msg && *msg) ? msg : "(the library gave no message)";
}

// Holds the FP environment for the lifetime of the object
struct fpGuard
{
    std::fenv_t env;
    fpGuard() { std::feholdexcept(&env); }
    ~fpGuard() { std::feclearexcept(FE_ALL_EXCEPT); std::fesetenv(&env); }
};

} // End anonymous namespace


Foam::wallImpact::modelPtr Foam::wallImpact::closedForm()
{
    WiModel* m = nullptr;
    {
        fpGuard guard;
        m = wi_model_closed_form();
    }
    if (!m)
    {
        FatalErrorInFunction
            << "wallimpact: wi_model_closed_form() failed: " << lastError()
            << exit(FatalError);
    }
    return modelPtr(m, wi_model_free);
}


namespace
{

//- A model from a file by one of the library's loaders; FatalError naming the
//  file, the library's message and the dictionary entry to fix
Foam::wallImpact::modelPtr loadFile
(
    WiModel* (*loader)(const char*),
    const Foam::fileName& path,
    const Foam::word& kind,
    const char* what,       // "table", "Weibull fit"
    const char* entry       // "tables", "weibull"
)
{
    using namespace Foam;
    WiModel* m = nullptr;
    {
        fpGuard guard;
        m = loader(path.c_str());
    }
    if (!m)
    {
        FatalErrorInFunction
            << "wallimpact: cannot load the " << kind << " " << what << " "
            << path << ":" << nl << "    " << lastError() << nl
            << "Fix '" << entry << " { " << kind << " \"<path>\"; }' in "
            << "wallImpactDetachmentCoeffs, or use 'model closedForm;'."
            << exit(FatalError);
    }
    return wallImpact::modelPtr(m, wi_model_free);
}

} // End anonymous namespace


Foam::wallImpact::modelPtr Foam::wallImpact::weibull
(
    const fileName& path,
    const word& kind
)
{
    return loadFile(wi_model_weibull, path, kind, "Weibull fit", "weibull");
}


Foam::wallImpact::modelPtr Foam::wallImpact::fromTable
(
    const fileName& path,
    const word& kind
)
{
    return loadFile(wi_model_from_table, path, kind, "table", "tables");
}


bool Foam::wallImpact::hasRebound(const WiModel* model)
{
    WiRebound rb;
    int32_t s = WI_OK;
    {
        fpGuard guard;
        s = wi_rebound(model, 1.0, 0.5, 0.0, 1.0, &rb);
    }
    if (s == WI_ERR_UNSUPPORTED)
    {
        return false;
    }
    if (s != WI_OK && s != WI_CLAMPED)
    {
        FatalErrorInFunction
            << "wallimpact: wi_rebound probe failed (status " << s << "): "
            << lastError() << exit(FatalError);
    }
    return true;
}


namespace
{

bool unitInterval(const double x)
{
    return x >= 0 && x <= 1;
}

bool finite3(const double v[3])
{
    return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

} // End anonymous namespace


void Foam::wallImpact::impact
(
    const WiModel* model,
    const bool withRebound,
    const bool rebound,
    const vector& Urel,
    const vector& omega,
    const vector& nw,
    const scalar remaining,
    const scalar carrierDiameter,
    const scalar history,
    impactResult& out
)
{
    if (rebound && !withRebound)
    {
        FatalErrorInFunction
            << "wallimpact: a DEM rebound was asked of a model without "
            << "rebound data" << exit(FatalError);
    }

    // The library wants the normal pointing from the wall into the fluid
    const double v[3] = {Urel.x(), Urel.y(), Urel.z()};
    const double w[3] = {omega.x(), omega.y(), omega.z()};
    const double n[3] = {-nw.x(), -nw.y(), -nw.z()};

    int32_t sFrame = WI_OK;
    int32_t sDet = WI_OK;
    int32_t sWorld = WI_OK;
    WiImpact& imp = out.frame;
    WiQuery q = {0, 0, 0, remaining, carrierDiameter, history};
    WiResult res;
    res.fraction = res.deposited = 0;
    res.remaining_after = remaining;
    res.history_after = history;
    double vOut[3] = {0, 0, 0};
    double wOut[3] = {0, 0, 0};
    {
        fpGuard guard;
        sFrame = wi_impact_frame(v, w, n, &imp);
        if (sFrame == WI_OK || sFrame == WI_CLAMPED)
        {
            q.speed_m_s = imp.speed_m_s;
            q.angle_rad = imp.angle_rad;
            q.spin_y_rad_s = imp.spin_y_rad_s;
            sDet = wi_evaluate(model, &q, &res);
            if (rebound && (sDet == WI_OK || sDet == WI_CLAMPED))
            {
                sWorld = wi_result_to_world(&imp, &res, vOut, wOut);
            }
        }
    }

    if (sFrame != WI_OK && sFrame != WI_CLAMPED)
    {
        FatalErrorInFunction
            << "wallimpact: wi_impact_frame failed (status " << sFrame
            << "): " << lastError() << nl
            << "    velocity " << Urel << " m/s, angular velocity " << omega
            << " rad/s, patch normal " << nw << nl
            << exit(FatalError);
    }
    if (sDet != WI_OK && sDet != WI_CLAMPED)
    {
        FatalErrorInFunction
            << "wallimpact: wi_evaluate failed (status " << sDet
            << "): " << lastError() << nl
            << "    speed " << imp.speed_m_s << " m/s, angle "
            << imp.angle_rad << " rad, spin_y " << imp.spin_y_rad_s
            << " rad/s, remaining " << remaining << ", carrier diameter "
            << carrierDiameter << " m, history " << history << nl
            << exit(FatalError);
    }
    if (sWorld != WI_OK)
    {
        FatalErrorInFunction
            << "wallimpact: wi_result_to_world failed (status " << sWorld
            << "): " << lastError() << nl
            << "    speed " << imp.speed_m_s << " m/s, angle "
            << imp.angle_rad << " rad, spin_y " << imp.spin_y_rad_s
            << " rad/s, remaining " << remaining << nl
            << exit(FatalError);
    }

    // wi_evaluate gives the deposited share at this remaining load for
    // every model (0 for the closed form and Weibull)
    const scalar f = res.fraction;
    const scalar dep = res.deposited;
    const double after = res.remaining_after;

    if
    (
        !(unitInterval(f) && dep >= 0 && dep <= f && after >= 0
       && after <= remaining && std::isfinite(res.history_after)
       && res.history_after >= 0)
     || (rebound && !(finite3(vOut) && finite3(wOut)))
    )
    {
        FatalErrorInFunction
            << "wallimpact: the library returned a fraction " << f
            << " (deposited " << dep << ", remaining after " << after
            << ") outside [0, 1] or a non-finite rebound for speed "
            << imp.speed_m_s << " m/s, angle " << imp.angle_rad
            << " rad, remaining " << remaining << "; this is a bug in "
            << "libwallimpact, please report it." << exit(FatalError);
    }

    out.fraction = f;
    out.deposited = dep;
    out.remainingAfter = after;
    out.historyAfter = res.history_after;
    out.clamped = (sFrame == WI_CLAMPED || sDet == WI_CLAMPED);
    out.diameterOutside = false;
    if (sDet == WI_CLAMPED && carrierDiameter > 0)
    {
        // Inside every shipped table's and fit's axes: only the diameter
        // can be clamped here
        const WiQuery probe = {1.0, 0.5, 0.0, 1.0, carrierDiameter, 0.0};
        WiResult pr;
        int32_t sProbe = WI_OK;
        {
            fpGuard guard;
            sProbe = wi_evaluate(model, &probe, &pr);
        }
        if (sProbe != WI_OK && sProbe != WI_CLAMPED)
        {
            FatalErrorInFunction
                << "wallimpact: wi_evaluate (diameter probe) failed (status "
                << sProbe << "): " << lastError() << nl
                << "    carrier diameter " << carrierDiameter << " m" << nl
                << exit(FatalError);
        }
        out.diameterOutside = (sProbe == WI_CLAMPED);
    }
    if (rebound)
    {
        out.U = vector(vOut[0], vOut[1], vOut[2]);
        out.omega = vector(wOut[0], wOut[1], wOut[2]);
    }
}


std::string Foam::wallImpact::describe(const WiModel* model)
{
    const char* d = wi_model_describe(model);
    return d ? std::string(d) : std::string("(no description)");
}
