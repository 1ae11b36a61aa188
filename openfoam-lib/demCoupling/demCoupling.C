/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | OpenFOAM: The Open Source CFD Toolbox
   \\    /   O peration     |
    \\  /    A nd           | www.openfoam.com
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    This file is part of the demPimpleFoam project (GPL-3.0-or-later), built
    against OpenFOAM v1912.

\*---------------------------------------------------------------------------*/

#include "demCouplingTools.H"

#include "fvc.H"
#include "interpolationCellPoint.H"
#include "meshSearch.H"
#include "passiveParticleCloud.H"
#include "zeroGradientFvPatchFields.H"

#include <chrono>

using namespace Foam::demCouplingTools;

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
    defineTypeNameAndDebug(demCoupling, 0);
}


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

bool Foam::demCoupling::readProperties()
{
    const Time& runTime = mesh_.time();
    IOobject io
    (
        "demProperties",
        runTime.constant(),
        mesh_,
        IOobject::MUST_READ,
        IOobject::NO_WRITE
    );

    if (!io.typeHeaderOk<IOdictionary>(true))
    {
        if (isFile(runTime.path()/runTime.constant()/"demProperties"))
        {
            FatalErrorInFunction
                << io.objectPath() << " has no FoamFile header"
                << exit(FatalError);
        }
        Info<< "DEM: no constant/demProperties: single-phase flow" << endl;
        return false;
    }

    dict_.reset(new IOdictionary(io));
    return true;
}


bool Foam::demCoupling::onCellBoundary
(
    const point& p,
    const label celli
) const
{
    // Inside or on every face plane, within 1e-9 of the cell's size
    const scalar tol = 1e-9*cbrt(mesh_.cellVolumes()[celli]);
    const labelList& owner = mesh_.faceOwner();
    for (const label facei : mesh_.cells()[celli])
    {
        const vector& Sf = mesh_.faceAreas()[facei];
        const vector outward = (owner[facei] == celli ? Sf : -Sf)/mag(Sf);
        if (((p - mesh_.faceCentres()[facei]) & outward) > tol)
        {
            return false;
        }
    }
    return true;
}


Foam::label Foam::demCoupling::findCell
(
    const point& p,
    const label hint
) const
{
    // Previous cell, then its face neighbours, then the mesh's octree. A
    // point on the previous cell's boundary (within round-off of a face plane,
    // e.g. a particle placed on a mesh edge) stays in it: the tet test can
    // answer "outside" there for every cell around, and the octree then picks
    // one of them by the round-off of each step, the voidage jumping between
    // cells (and ddt(voidage) with it)
    if (hint >= 0)
    {
        if (mesh_.pointInCell(p, hint) || onCellBoundary(p, hint))
        {
            return hint;
        }
        for (const label nbr : mesh_.cellCells()[hint])
        {
            if (mesh_.pointInCell(p, nbr))
            {
                return nbr;
            }
        }
    }

    return mesh_.findCell(p);
}


Foam::label Foam::demCoupling::locate()
{
    // The cells live in the scene: each particle's previous cell is the hint
    const rust::Slice<const double> x = scene_->positions();
    const rust::Slice<std::int32_t> cells = scene_->cells_mut();
    const label n = cells.size();

    label nOutside = 0;
    for (label i = 0; i < n; ++i)
    {
        cells[i] = findCell(pointAt(x, i), cells[i]);
        if (cells[i] < 0)
        {
            ++nOutside;
        }
    }

    return nOutside;
}


void Foam::demCoupling::checkInMesh() const
{
    const rust::Slice<const double> x = scene_->positions();
    const rust::Slice<const std::int32_t> cells = scene_->cells();
    const rust::Slice<const std::uint64_t> ids = scene_->ids();
    for (label i = 0; i < label(cells.size()); ++i)
    {
        if (cells[i] < 0)
        {
            FatalIOErrorInFunction(dict_())
                << "particles[" << label(ids[i]) << "]: position "
                << pointAt(x, i) << " is outside the mesh (bounds "
                << mesh_.bounds() << ")" << exit(FatalIOError);
        }
    }
}


void Foam::demCoupling::removeLost()
{
    std::size_t nRemoved = 0;
    try
    {
        fpeGuard guard;
        nRemoved = dem::remove_lost(*scene_);
    }
    catch (const rust::Error& e)
    {
        FatalErrorInFunction
            << e.what() << exit(FatalError);
    }

    nLost_ += label(nRemoved);
    Info<< "DEM: removed " << label(nRemoved)
        << " particles that left the mesh (" << nLost_ << " since start)"
        << endl;
}


void Foam::demCoupling::interpolateFluid()
{
    const rust::Slice<const double> x = scene_->positions();
    const rust::Slice<const std::int32_t> cells = scene_->cells();
    const label n = cells.size();

    Ufluid_.setSize(n);
    voidageAtParticles_.setSize(n);
    halfVorticity_.setSize(fluidTorque_ ? n : 0);
    gradp_.setSize(pressureGradientForce_ ? n : 0);
    if (n == 0)
    {
        return;
    }
    if (kernel_)
    {
        // The weights of the last exchange, at these same positions: the
        // particle sees the kernel average of what its cells receive
        for (label i = 0; i < n; ++i)
        {
            Ufluid_[i] = kernelAverage(U_, i);
            voidageAtParticles_[i] = kernelAverage(voidage_, i);
        }
        if (fluidTorque_)
        {
            const volVectorField halfVorticity(0.5*fvc::curl(U_));
            for (label i = 0; i < n; ++i)
            {
                halfVorticity_[i] = kernelAverage(halfVorticity, i);
            }
        }
        if (pressureGradientForce_)
        {
            const volVectorField gradp(fvc::grad(p_));
            for (label i = 0; i < n; ++i)
            {
                gradp_[i] = kernelAverage(gradp, i);
            }
        }
        return;
    }

    {
        const interpolationCellPoint<vector> UInterp(U_);
        for (label i = 0; i < n; ++i)
        {
            Ufluid_[i] = UInterp.interpolate(pointAt(x, i), cells[i]);
            voidageAtParticles_[i] = voidage_[cells[i]];
        }
    }

    if (fluidTorque_)
    {
        const volVectorField halfVorticity(0.5*fvc::curl(U_));
        const interpolationCellPoint<vector> interp(halfVorticity);
        for (label i = 0; i < n; ++i)
        {
            halfVorticity_[i] = interp.interpolate(pointAt(x, i), cells[i]);
        }
    }

    if (pressureGradientForce_)
    {
        const volVectorField gradp(fvc::grad(p_));
        const interpolationCellPoint<vector> interp(gradp);
        for (label i = 0; i < n; ++i)
        {
            gradp_[i] = interp.interpolate(pointAt(x, i), cells[i]);
        }
    }
}


dem::StepReport Foam::demCoupling::advance(const scalar Dt)
{
    // Empty slices for what the scene does not use
    const vectorField noVectors;
    const scalarField noScalars;
    dem::StepReport r = dem::StepReport();
    try
    {
        fpeGuard guard;
        r = dem::advance
        (
            *scene_,
            Dt,
            doubles(coupled_ ? Ufluid_ : noVectors),
            doubles(fluidTorque_ ? halfVorticity_ : noVectors),
            doubles(pressureGradientForce_ ? gradp_ : noVectors),
            doubles(coupled_ ? voidageAtParticles_ : noScalars),
            doubles(undisturbed_ ? kernelRadius_ : noScalars),
            doubles(undisturbed_ ? cellSize_ : noScalars)
        );
    }
    catch (const rust::Error& e)
    {
        const std::string saved(saveLastGood_ ? saveLastGood_() : "");
        FatalErrorInFunction
            << "t = " << mesh_.time().timeName() << " s: " << e.what()
            << (saved.empty() ? "" : "\n    ") << saved.c_str()
            << exit(FatalError);
    }
    return r;
}


void Foam::demCoupling::exchange()
{
    std::size_t nClipped = 0;
    if (kernel_ || undisturbed_)
    {
        spreadParticles();
    }
    try
    {
        fpeGuard guard;
        if (kernel_)
        {
            nClipped = dem::exchange_spread
            (
                *scene_,
                doubles(mesh_.V().field()),
                rust::Slice<const std::uint32_t>
                (
                    kernelOffsets_.data(),
                    kernelOffsets_.size()
                ),
                rust::Slice<const std::int32_t>
                (
                    kernelCells_.data(),
                    kernelCells_.size()
                ),
                rust::Slice<const double>
                (
                    kernelWeights_.data(),
                    kernelWeights_.size()
                ),
                doubles(voidage_.primitiveFieldRef()),
                doubles(Ksp_.primitiveFieldRef()),
                doubles(KUp_.primitiveFieldRef())
            );
        }
        else
        {
            nClipped = dem::exchange
            (
                *scene_,
                doubles(mesh_.V().field()),
                doubles(voidage_.primitiveFieldRef()),
                doubles(Ksp_.primitiveFieldRef()),
                doubles(KUp_.primitiveFieldRef())
            );
        }
    }
    catch (const rust::Error& e)
    {
        FatalErrorInFunction
            << e.what() << exit(FatalError);
    }

    voidage_.correctBoundaryConditions();
    Ksp_.correctBoundaryConditions();
    KUp_.correctBoundaryConditions();

    if (nClipped)
    {
        Info<< "DEM: voidage clipped at minVoidage in " << label(nClipped)
            << " cells" << endl;
    }
}


bool Foam::demCoupling::due(scalar& Dt, scalar& tEnd) const
{
    // couplingInterval N > 1: at the first fluid step of an interval the
    // particles are advanced over all N steps (to the end time at most);
    // at the other N - 1 steps they are already there and the exchange
    // fields are held. The target time is set from the step's start, so a
    // changed deltaT is caught up at the next DEM call.
    const Time& runTime = mesh_.time();
    const scalar deltaT = runTime.deltaTValue();
    Dt = deltaT;
    tEnd = runTime.value();
    if (couplingInterval_ == 1)
    {
        return true;
    }

    if (demTime_ > runTime.value() - 0.5*deltaT)
    {
        Info<< "DEM: not evolved (couplingInterval " << couplingInterval_
            << "): particles at t = " << demTime_
            << ", exchange fields held" << endl;
        return false;
    }
    tEnd = min
    (
        runTime.value() + (couplingInterval_ - 1)*deltaT,
        runTime.endTime().value()
    );
    tEnd = max(tEnd, runTime.value());
    Dt = tEnd - demTime_;
    return true;
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::demCoupling::demCoupling
(
    const volVectorField& U,
    const volScalarField& p
)
:
    regIOobject
    (
        IOobject
        (
            "demCoupling",
            U.mesh().time().timeName(),
            U.mesh(),
            IOobject::NO_READ,
            IOobject::NO_WRITE
        )
    ),
    mesh_(U.mesh()),
    U_(U),
    p_(p),
    dict_(),
    scene_(nullptr),
    active_(false),
    coupled_(false),
    formulation_(A),
    pressureGradientForce_(false),
    fluidTorque_(false),
    voidage_
    (
        IOobject
        (
            "voidage",
            mesh_.time().timeName(),
            mesh_,
            IOobject::NO_READ,
            IOobject::AUTO_WRITE
        ),
        mesh_,
        dimensionedScalar("one", dimless, 1.0),
        zeroGradientFvPatchScalarField::typeName
    ),
    Ksp_
    (
        IOobject
        (
            "Ksp",
            mesh_.time().timeName(),
            mesh_,
            IOobject::NO_READ,
            IOobject::NO_WRITE
        ),
        mesh_,
        dimensionedScalar(dimless/dimTime, Zero),
        zeroGradientFvPatchScalarField::typeName
    ),
    KUp_
    (
        IOobject
        (
            "KUp",
            mesh_.time().timeName(),
            mesh_,
            IOobject::NO_READ,
            IOobject::NO_WRITE
        ),
        mesh_,
        dimensionedVector(dimAcceleration, Zero),
        zeroGradientFvPatchVectorField::typeName
    ),
    nLost_(0),
    couplingInterval_(1),
    demTime_(U.mesh().time().value()),
    injecting_(false),
    gravity_(Zero),
    wallTime_(0.0)
{
    // Keep the previous step's voidage for ddt(eps)
    voidage_.oldTime();

    if (!readProperties())
    {
        return;
    }
    readSettings();
    // Before the walls: the injectors' largest diameter sets the wall bins
    injecting_ = setInjectors();
    // Before the walls too: the restored largest diameter sets their bins
    const bool restored = restoreState();

    if (scene_->size() == 0 && !injecting_)
    {
        Info<< "DEM: no particles and no injection in constant/demProperties:"
            << " single-phase flow" << endl;
        return;
    }

    if (Pstream::parRun())
    {
        FatalErrorInFunction
            << "particles in a parallel run are not supported yet"
            << " (design.md section 8): run serial" << exit(FatalError);
    }

    active_ = true;

    setWalls();
    if (!restored)
    {
        checkStart();
    }
    findPatches();
    logModels();

    // Every particle must start inside the mesh
    if (locate())
    {
        checkInMesh();
    }

    if (coupled_)
    {
        exchange();
        Ksp_.writeOpt() = IOobject::AUTO_WRITE;
        KUp_.writeOpt() = IOobject::AUTO_WRITE;
    }

    createOutput();

    if (couplingInterval_ > 1)
    {
        Info<< "DEM: couplingInterval " << couplingInterval_
            << ": the DEM is evolved once every " << couplingInterval_
            << " fluid steps, by " << couplingInterval_ << " deltaT;"
            << " the exchange fields are held in between" << endl;
    }
}


// * * * * * * * * * * * * * * * * Destructor  * * * * * * * * * * * * * * * //

Foam::demCoupling::~demCoupling()
{
    if (active_)
    {
        double total = 0;
        for (const double t : wallTime_)
        {
            total += t;
        }
        Info<< "DEM: wall time of the coupled steps " << total << " s:"
            << " interpolation " << wallTime_[0]
            << ", DEM advance " << wallTime_[1]
            << ", injection " << wallTime_[2]
            << ", location and exits " << wallTime_[3]
            << ", exchange fields " << wallTime_[4]
            << ", output " << wallTime_[5] << " s" << endl;
    }
    if (scene_)
    {
        // Back into a Box, which drops the scene on the Rust side
        rust::Box<dem::Scene>::from_raw(scene_);
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::demCoupling::evolve()
{
    if (!active_)
    {
        return;
    }

    if (mesh_.moving() || mesh_.topoChanging())
    {
        FatalErrorInFunction
            << "moving or changing meshes are not supported with particles"
            << " (the walls are handed to the DEM once)" << exit(FatalError);
    }

    scalar Dt, tEnd;
    if (!due(Dt, tEnd))
    {
        return;
    }

    // The coupled step (design.md section 3). The particles were located at
    // the end of the previous step (or at start): interpolate the fluid at
    // them, advance the DEM, locate them again and drop those that left,
    // then hand the exchange fields to the fluid.
    // The particles injected in (demTime, tEnd] join after the advance, at
    // tEnd, and are located with the others; a particle without a cell
    // then is counted by the patch its path from x0 crossed and removed.
    typedef std::chrono::steady_clock clock;
    clock::time_point t0 = clock::now();
    // Adds the time since the last lap to part k
    const auto lap = [this, &t0](const label k)
    {
        const clock::time_point now = clock::now();
        wallTime_[k] += std::chrono::duration<double>(now - t0).count();
        t0 = now;
    };
    if (coupled_)
    {
        interpolateFluid();
    }
    lap(0);
    const label n0 = scene_->size();
    {
        const rust::Slice<const double> x = scene_->positions();
        x0_.setSize(n0);
        forAll(x0_, i)
        {
            x0_[i] = pointAt(x, i);
        }
    }
    const dem::StepReport r = advance(Dt);
    lap(1);
    if (injecting_)
    {
        try
        {
            fpeGuard guard;
            dem::inject(*scene_, demTime_, tEnd);
        }
        catch (const rust::Error& e)
        {
            FatalErrorInFunction
                << "t = " << tEnd << " s: " << e.what() << exit(FatalError);
        }
    }
    lap(2);
    if (locate())
    {
        leave(n0, tEnd);
    }
    checkBookkeeping(tEnd);
    lap(3);
    if (coupled_)
    {
        exchange();
    }
    lap(4);

    demTime_ = tEnd;
    report(r, Dt, tEnd);
    lap(5);
}


Foam::tmp<Foam::volScalarField> Foam::demCoupling::ddtVoidage() const
{
    if (active_ && coupled_)
    {
        return fvc::ddt(voidage_);
    }

    // Exactly zero, so the pressure equation is pimpleFoam's
    return volScalarField::New
    (
        "ddt(voidage)",
        mesh_,
        dimensionedScalar(dimless/dimTime, Zero)
    );
}


Foam::string Foam::demCoupling::particlesInCell(const label celli) const
{
    OStringStream os;
    label n = 0;
    if (active_)
    {
        const rust::Slice<const std::int32_t> cells = scene_->cells();
        const rust::Slice<const std::uint64_t> ids = scene_->ids();
        const rust::Slice<const double> v = scene_->velocities();
        const rust::Slice<const double> d = scene_->diameters();
        for (label i = 0; i < label(cells.size()); ++i)
        {
            if (cells[i] != celli)
            {
                continue;
            }
            if (n < 5)
            {
                os  << (n ? ", " : "") << "particles[" << label(ids[i])
                    << "] (d " << d[i] << " m, |Up| "
                    << mag(pointAt(v, i)) << " m/s)";
            }
            ++n;
        }
    }
    if (n == 0)
    {
        return "no particle in it";
    }
    if (n > 5)
    {
        os  << " and " << n - 5 << " more";
    }
    return os.str();
}


Foam::string Foam::demCoupling::fastestParticle() const
{
    if (!active_ || scene_->size() == 0)
    {
        return "none";
    }
    const rust::Slice<const std::int32_t> cells = scene_->cells();
    const rust::Slice<const std::uint64_t> ids = scene_->ids();
    const rust::Slice<const double> x = scene_->positions();
    const rust::Slice<const double> v = scene_->velocities();
    const rust::Slice<const double> d = scene_->diameters();
    label fastest = 0;
    for (label i = 1; i < label(cells.size()); ++i)
    {
        if (magSqr(pointAt(v, i)) > magSqr(pointAt(v, fastest)))
        {
            fastest = i;
        }
    }
    OStringStream os;
    os  << "particles[" << label(ids[fastest]) << "] (d " << d[fastest]
        << " m) at " << pointAt(x, fastest) << " in cell " << cells[fastest]
        << ", |Up| " << mag(pointAt(v, fastest)) << " m/s";
    return os.str();
}


Foam::scalar Foam::demCoupling::particleCourant
(
    const scalar deltaT,
    label& id
) const
{
    id = -1;
    scalar CoMax = 0;
    if (!active_)
    {
        return CoMax;
    }
    const rust::Slice<const std::int32_t> cells = scene_->cells();
    const rust::Slice<const std::uint64_t> ids = scene_->ids();
    const rust::Slice<const double> v = scene_->velocities();
    for (label i = 0; i < label(cells.size()); ++i)
    {
        if (cells[i] < 0)
        {
            continue;
        }
        const scalar Co =
            mag(pointAt(v, i))*deltaT/Foam::cbrt(mesh_.V()[cells[i]]);
        if (!(Co <= CoMax))
        {
            CoMax = Co;
            id = label(ids[i]);
        }
    }
    return CoMax;
}


// ************************************************************************* //
