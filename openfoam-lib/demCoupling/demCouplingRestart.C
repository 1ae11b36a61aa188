/*---------------------------------------------------------------------------*\
    Part of Foam::demCoupling (demPimpleFoam project, GPL-3.0-or-later, built
    against OpenFOAM v1912); the class is documented in demCoupling.H.

Description
    Restart: at every write time the DEM's whole state goes to
    <time>/uniform/dem/state (src/scene/restart.rs: particles with their
    forces, pair springs keyed by global id pairs, wall springs keyed by
    particle id and wall feature, the neighbour list, the held sub-step
    speed, the fluid at the particles, the bookkeeping, each injector's
    count and ChaCha8 word position, the DEM time).  Rust writes the text,
    its doubles in shortest round-trip form, so the state is exact whatever
    writePrecision and writeFormat are; it is written to state.tmp and
    renamed, so that a run killed while writing leaves the last whole state.
    A run started at a time with that file resumes from it.

\*---------------------------------------------------------------------------*/

#include "demCouplingTools.H"

#include "Time.H"
#include "OSspecific.H"
#include "cloud.H"

#include <fstream>
#include <sstream>

using namespace Foam::demCouplingTools;

// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

Foam::fileName Foam::demCoupling::statePath() const
{
    const Time& runTime = mesh_.time();
    return runTime.timePath()/"uniform"/"dem"/"state";
}


bool Foam::demCoupling::restoreState()
{
    const Time& runTime = mesh_.time();
    const fileName path(statePath());
    if (!isFile(path))
    {
        if (isDir(runTime.timePath()/cloud::prefix/"dem"))
        {
            FatalErrorInFunction
                << runTime.timeName()/cloud::prefix/"dem" << " is there but "
                << runTime.timeName()/"uniform"/"dem"/"state" << " is not"
                << " (written by an older build, or by hand): the particles"
                << " cannot resume. Remove " << runTime.timeName()/cloud::prefix
                << " to start them from constant/demProperties"
                << exit(FatalError);
        }
        return false;
    }

    std::ifstream is(path.c_str());
    std::stringstream text;
    text << is.rdbuf();
    if (!is)
    {
        FatalErrorInFunction
            << "cannot read " << path << exit(FatalError);
    }

    try
    {
        fpeGuard guard;
        demTime_ = dem::restore_state(*scene_, text.str());
    }
    catch (const rust::Error& e)
    {
        FatalErrorInFunction
            << path << ": " << e.what() << exit(FatalError);
    }

    Info<< "DEM: resumed from " << runTime.timeName()/"uniform"/"dem"/"state"
        << ": " << label(scene_->size()) << " particles at t = " << demTime_
        << " s (" << label(dem::injected(*scene_)) << " injected, "
        << label(dem::lost(*scene_)) << " lost since the start)" << endl;
    return true;
}


void Foam::demCoupling::writeState() const
{
    if (!Pstream::master())
    {
        return;
    }
    rust::String text;
    {
        fpeGuard guard;
        text = dem::state_text(*scene_, demTime_, "state");
    }
    writeStateText(statePath(), std::string(text));
}


void Foam::demCoupling::keepGoodState()
{
    if (active_)
    {
        fpeGuard guard;
        dem::keep_state(*scene_, demTime_);
    }
}


bool Foam::demCoupling::writeGoodState(const word& timeName) const
{
    if (!active_ || !Pstream::master())
    {
        return false;
    }
    rust::String text;
    {
        fpeGuard guard;
        text = dem::kept_state_text(*scene_, "state");
    }
    if (text.empty())
    {
        return false;
    }
    writeStateText
    (
        mesh_.time().path()/timeName/"uniform"/"dem"/"state",
        std::string(text)
    );
    return true;
}


void Foam::demCoupling::writeStateText
(
    const fileName& path,
    const std::string& text
) const
{
    mkDir(path.path());

    const fileName tmp(path + ".tmp");
    {
        std::ofstream os(tmp.c_str());
        os << text;
        if (!os)
        {
            FatalErrorInFunction
                << "cannot write " << tmp << exit(FatalError);
        }
    }
    if (!mv(tmp, path))
    {
        FatalErrorInFunction
            << "cannot rename " << tmp << " to " << path << exit(FatalError);
    }
}


// ************************************************************************* //
