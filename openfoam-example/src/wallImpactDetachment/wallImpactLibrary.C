#include "wallImpactLibrary.H"
#include "error.H"
#include "IOstreams.H"

#include <cfenv>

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


Foam::wallImpact::modelPtr Foam::wallImpact::fromTable
(
    const fileName& path,
    const word& kind
)
{
    WiModel* m = nullptr;
    {
        fpGuard guard;
        m = wi_model_from_table(path.c_str());
    }
    if (!m)
    {
        FatalErrorInFunction
            << "wallimpact: cannot load the " << kind << " table "
            << path << ":" << nl << "    " << lastError() << nl
            << "Fix 'tables { " << kind << " \"<path>\"; }' in "
            << "wallImpactDetachmentCoeffs, or use 'model closedForm;'."
            << exit(FatalError);
    }
    return modelPtr(m, wi_model_free);
}


bool Foam::wallImpact::detach
(
    const WiModel* model,
    const vector& Urel,
    const vector& omega,
    const vector& nw,
    WiImpact& impact,
    scalar& fraction,
    scalar& deposited
)
{
    // The library wants the normal pointing from the wall into the fluid
    const double v[3] = {Urel.x(), Urel.y(), Urel.z()};
    const double w[3] = {omega.x(), omega.y(), omega.z()};
    const double n[3] = {-nw.x(), -nw.y(), -nw.z()};

    int32_t sFrame = WI_OK;
    int32_t sFrac = WI_OK;
    WiDetachment det = {0, 0, 0, 0};
    {
        fpGuard guard;
        sFrame = wi_impact_frame(v, w, n, &impact);
        if (sFrame == WI_OK || sFrame == WI_CLAMPED)
        {
            sFrac = wi_detachment
            (
                model,
                impact.speed_m_s,
                impact.angle_rad,
                impact.spin_y_rad_s,
                &det
            );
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
    if (sFrac != WI_OK && sFrac != WI_CLAMPED)
    {
        FatalErrorInFunction
            << "wallimpact: wi_detachment failed (status " << sFrac
            << "): " << lastError() << nl
            << "    speed " << impact.speed_m_s << " m/s, angle "
            << impact.angle_rad << " rad, spin_y " << impact.spin_y_rad_s
            << " rad/s" << nl
            << exit(FatalError);
    }
    const double f = det.fraction;
    if (!(f >= 0 && f <= 1 && det.deposited >= 0 && det.deposited <= f))
    {
        FatalErrorInFunction
            << "wallimpact: the library returned a fraction " << f
            << " (deposited " << det.deposited << ")" 
            << " outside [0, 1] for speed " << impact.speed_m_s
            << " m/s, angle " << impact.angle_rad << " rad; this is a bug "
            << "in libwallimpact, please report it." << exit(FatalError);
    }

    fraction = f;
    deposited = det.deposited;
    return sFrame == WI_CLAMPED || sFrac == WI_CLAMPED;
}


std::string Foam::wallImpact::describe(const WiModel* model)
{
    const char* d = wi_model_describe(model);
    return d ? std::string(d) : std::string("(no description)");
}
