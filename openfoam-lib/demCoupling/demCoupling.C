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

// The Rust side first: the generated header alone does not declare
// rust::Error, and both must precede OpenFOAM's headers (design.md section 6)
#include "rust/cxx.h"
#include "dem/src/bridge.rs.h"

#include "demCoupling.H"
#include "fvc.H"
#include "interpolationCellPoint.H"
#include "passiveParticleCloud.H"
#include "uniformDimensionedFields.H"
#include "uindirectPrimitivePatch.H"
#include "wallPolyPatch.H"
#include "zeroGradientFvPatchFields.H"
#include "DynamicList.H"
#include "HashSet.H"

#include <fenv.h>
#include <cstdint>
#include <string>
#include <unordered_map>

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
    defineTypeNameAndDebug(demCoupling, 0);
}

// Slices over OpenFOAM's own storage: a vectorField is 3 n contiguous doubles
static_assert(sizeof(Foam::vector) == 3*sizeof(double), "vector is 3 doubles");
static_assert(sizeof(Foam::scalar) == sizeof(double), "scalar is double (WM_DP)");
static_assert(sizeof(Foam::label) == sizeof(std::int32_t), "label is 32 bit");


// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace
{

//- OpenFOAM traps floating-point exceptions (FOAM_SIGFPE); the DEM checks
//  its own results for finiteness instead (design.md section 6), so the
//  traps are off while Rust runs and restored, with clean flags, after.
class fpeGuard
{
    const int saved_;

public:

    fpeGuard()
    :
        saved_(fegetexcept())
    {
        fedisableexcept(FE_ALL_EXCEPT);
    }

    ~fpeGuard()
    {
        feclearexcept(FE_ALL_EXCEPT);
        if (saved_ > 0)
        {
            feenableexcept(saved_);
        }
    }
};


template<class Type>
rust::Slice<const double> doubles(const Foam::UList<Type>& f)
{
    return rust::Slice<const double>
    (
        reinterpret_cast<const double*>(f.cdata()),
        Foam::pTraits<Type>::nComponents*f.size()
    );
}


template<class Type>
rust::Slice<double> doubles(Foam::UList<Type>& f)
{
    return rust::Slice<double>
    (
        reinterpret_cast<double*>(f.data()),
        Foam::pTraits<Type>::nComponents*f.size()
    );
}


rust::Slice<const std::int32_t> int32s(const Foam::labelUList& f)
{
    return rust::Slice<const std::int32_t>(f.cdata(), f.size());
}


std::array<double, 3> array3(const Foam::vector& v)
{
    return {{v.x(), v.y(), v.z()}};
}


Foam::point pointAt(const rust::Slice<const double>& x, const Foam::label i)
{
    return Foam::point(x[3*i], x[3*i + 1], x[3*i + 2]);
}


rust::String rustString(const std::string& s)
{
    return rust::String(s);
}

} // End anonymous namespace


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

void Foam::demCoupling::readSettings()
{
    const Time& runTime = mesh_.time();
    const dictionary& dict = dict_();

    // Keywords missing here raise OpenFOAM's FatalIOError, which names the
    // file and the keyword; the values are validated by the Rust side.
    const dictionary& couplingDict = dict.subDict("coupling");

    const word formulation
    (
        couplingDict.getOrDefault<word>("formulation", "A")
    );
    const word dragModel(couplingDict.get<word>("dragModel"));
    coupled_ = (dragModel != "none");
    pressureGradientForce_ =
        coupled_
     && couplingDict.getOrDefault<Switch>("pressureGradientForce", true);
    fluidTorque_ =
        coupled_ && couplingDict.getOrDefault<Switch>("fluidTorque", true);

    dem::Settings s = dem::Settings();
    s.fluid_coupling = coupled_;
    s.drag_model = rustString(dragModel);
    s.formulation = rustString(formulation);
    s.pressure_gradient_force = pressureGradientForce_;
    s.fluid_torque = fluidTorque_;
    s.min_voidage = couplingDict.getOrDefault<scalar>("minVoidage", 0.3);

    // Default from the bouncingBall sweep: 60 keeps every bounce's restitution
    // within 0.2 %; the seed's 30 gives up to 0.34 % (cases/bouncingBall/README.md)
    s.collision_resolution_steps =
        dict.getOrDefault<scalar>("collisionResolutionSteps", 60);

    couplingInterval_ = dict.getOrDefault<label>("couplingInterval", 1);
    if (couplingInterval_ < 1)
    {
        FatalIOErrorInFunction(dict)
            << "couplingInterval = " << couplingInterval_
            << ": must be a whole number >= 1 (fluid steps per DEM call)"
            << exit(FatalIOError);
    }
    s.min_impact_velocity = dict.getOrDefault<scalar>("minImpactVelocity", 0.1);
    s.neighbour_skin = dict.getOrDefault<scalar>("neighbourSkin", 0.5);

    for (const entry& e : dict.subDict("materials"))
    {
        if (!e.isDict())
        {
            FatalIOErrorInFunction(dict)
                << "materials: entry " << e.keyword()
                << " is not a dictionary { density ..; youngsModulus ..;"
                << " poissonRatio ..; }" << exit(FatalIOError);
        }
        const dictionary& md = e.dict();

        dem::MaterialSettings m = dem::MaterialSettings();
        m.name = rustString(e.keyword());
        m.density = md.get<scalar>("density");
        m.youngs_modulus = md.get<scalar>("youngsModulus");
        m.poisson_ratio = md.get<scalar>("poissonRatio");
        s.materials.push_back(m);
    }
    s.wall_material = rustString(dict.get<word>("wallMaterial"));

    for (const word name : {"pairInteraction", "wallInteraction"})
    {
        const dictionary& id = dict.subDict(name);

        dem::InteractionSettings i = dem::InteractionSettings();
        i.restitution = id.get<scalar>("restitution");
        i.friction = id.get<scalar>("friction");
        i.cohesion_energy_density = id.get<scalar>("cohesionEnergyDensity");
        (name == "pairInteraction" ? s.pair_interaction : s.wall_interaction)
            = i;
    }

    const uniformDimensionedVectorField g
    (
        IOobject
        (
            "g",
            runTime.constant(),
            mesh_,
            IOobject::MUST_READ,
            IOobject::NO_WRITE,
            false
        )
    );
    s.gravity = array3(g.value());

    if (coupled_)
    {
        // rho_f and the dynamic viscosity mu = rho_f nu (Newtonian only)
        const IOdictionary transport
        (
            IOobject
            (
                "transportProperties",
                runTime.constant(),
                mesh_,
                IOobject::MUST_READ,
                IOobject::NO_WRITE,
                false
            )
        );
        const word model(transport.get<word>("transportModel"));
        if (model != "Newtonian")
        {
            FatalIOErrorInFunction(transport)
                << "transportModel " << model << ": the DEM coupling needs"
                << " transportModel Newtonian (a constant viscosity)"
                << exit(FatalIOError);
        }
        const dimensionedScalar rho("rho", dimDensity, transport);
        const dimensionedScalar nu("nu", dimViscosity, transport);
        s.fluid_density = rho.value();
        s.fluid_viscosity = rho.value()*nu.value();
    }

    const boundBox& bb = mesh_.bounds();
    s.bounds_min = array3(bb.min());
    s.bounds_max = array3(bb.max());

    // particles ( { position (x y z); diameter d; material name; } ... );
    const List<dictionary> particleDicts
    (
        dict.get<List<dictionary>>("particles")
    );
    rust::Vec<dem::ParticleSettings> particles;
    particles.reserve(particleDicts.size());
    forAll(particleDicts, i)
    {
        const dictionary& pd = particleDicts[i];
        for (const word key : {"position", "diameter", "material"})
        {
            if (!pd.found(key))
            {
                FatalIOErrorInFunction(dict)
                    << "particles[" << i << "]: keyword " << key
                    << " is missing" << exit(FatalIOError);
            }
        }

        dem::ParticleSettings p = dem::ParticleSettings();
        p.position = array3(pd.get<vector>("position"));
        p.velocity = array3(pd.getOrDefault<vector>("velocity", Zero));
        p.angular_velocity =
            array3(pd.getOrDefault<vector>("angularVelocity", Zero));
        p.diameter = pd.get<scalar>("diameter");
        p.material = rustString(pd.get<word>("material"));
        particles.push_back(p);
    }

    // output { track (0 3 7); }: ids are the indices of the particles list
    trackIds_.clear();
    if (dict.found("output"))
    {
        const dictionary& outputDict = dict.subDict("output");
        trackIds_ = outputDict.getOrDefault<labelList>("track", labelList());
        labelHashSet seen;
        for (const label id : trackIds_)
        {
            if (id < 0 || id >= particleDicts.size())
            {
                FatalIOErrorInFunction(dict)
                    << "output/track: id " << id << " is not a particle: the"
                    << " ids are the indices 0 to " << particleDicts.size() - 1
                    << " of the particles list" << exit(FatalIOError);
            }
            if (!seen.insert(id))
            {
                FatalIOErrorInFunction(dict)
                    << "output/track: id " << id << " is given twice"
                    << exit(FatalIOError);
            }
        }
    }
    trackSlots_.setSize(trackIds_.size());
    trackSlots_ = -1;

    try
    {
        fpeGuard guard;
        rust::Box<dem::Scene> scene = dem::new_scene(s, particles);
        scene_ = scene.into_raw();
    }
    catch (const rust::Error& e)
    {
        FatalIOErrorInFunction(dict)
            << e.what() << exit(FatalIOError);
    }

    formulation_ = (formulation == "B" ? B : A);
}


void Foam::demCoupling::setWalls()
{
    // All wall faces as one patch, so a point shared by two wall patches
    // (a box edge) keeps one index and the walls form one connected surface
    DynamicList<label> wallFaces;
    string wallPatches;
    for (const polyPatch& pp : mesh_.boundaryMesh())
    {
        if (isA<wallPolyPatch>(pp))
        {
            wallPatches += (wallPatches.empty() ? "" : " ") + pp.name();
            forAll(pp, i)
            {
                wallFaces.append(pp.start() + i);
            }
        }
    }

    const uindirectPrimitivePatch walls
    (
        UIndirectList<face>(mesh_.faces(), wallFaces),
        mesh_.points()
    );
    const pointField& points = walls.localPoints();

    DynamicList<face> triangles(2*walls.size());
    for (const face& f : walls.localFaces())
    {
        f.triangles(points, triangles);
    }

    List<std::uint32_t> vertices(3*triangles.size());
    forAll(triangles, t)
    {
        for (label k = 0; k < 3; ++k)
        {
            vertices[3*t + k] = std::uint32_t(triangles[t][k]);
        }
    }

    try
    {
        fpeGuard guard;
        scene_->set_walls
        (
            doubles(points),
            rust::Slice<const std::uint32_t>(vertices.cdata(), vertices.size())
        );
    }
    catch (const rust::Error& e)
    {
        FatalErrorInFunction
            << "wall patches: " << e.what() << exit(FatalError);
    }

    Info<< "DEM: wall patches (" << wallPatches.c_str() << "): "
        << walls.size() << " faces, " << points.size() << " points, "
        << triangles.size() << " triangles" << endl;
}


Foam::label Foam::demCoupling::findCell
(
    const point& p,
    const label hint
) const
{
    // Previous cell, then its face neighbours, then the mesh's octree
    if (hint >= 0)
    {
        if (mesh_.pointInCell(p, hint))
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
    const rust::Slice<const double> x = scene_->positions();
    const label n = x.size()/3;

    if (cells_.size() != n)
    {
        cells_.setSize(n, -1);
    }

    label nOutside = 0;
    forAll(cells_, i)
    {
        cells_[i] = findCell(pointAt(x, i), cells_[i]);
        if (cells_[i] < 0)
        {
            ++nOutside;
        }
    }

    return nOutside;
}


void Foam::demCoupling::removeLost()
{
    // The scene may reorder its particles: carry the cells over by id
    std::unordered_map<std::uint64_t, label> cellOfId;
    {
        const rust::Slice<const std::uint64_t> ids = scene_->ids();
        forAll(cells_, i)
        {
            if (cells_[i] >= 0)
            {
                cellOfId[ids[i]] = cells_[i];
            }
        }
    }

    std::size_t nRemoved = 0;
    try
    {
        fpeGuard guard;
        nRemoved = scene_->remove_lost(int32s(cells_));
    }
    catch (const rust::Error& e)
    {
        FatalErrorInFunction
            << e.what() << exit(FatalError);
    }

    const rust::Slice<const std::uint64_t> ids = scene_->ids();
    cells_.setSize(ids.size());
    forAll(cells_, i)
    {
        const auto iter = cellOfId.find(ids[i]);
        if (iter == cellOfId.end())
        {
            FatalErrorInFunction
                << "dem::remove_lost kept particle id " << label(ids[i])
                << ", which has no cell" << exit(FatalError);
        }
        cells_[i] = iter->second;
    }

    nLost_ += label(nRemoved);
    Info<< "DEM: removed " << label(nRemoved)
        << " particles that left the mesh (" << nLost_ << " since start)"
        << endl;
}


void Foam::demCoupling::interpolateFluid()
{
    const rust::Slice<const double> x = scene_->positions();
    const label n = cells_.size();

    Ufluid_.setSize(n);
    voidageAtParticles_.setSize(n);
    halfVorticity_.setSize(fluidTorque_ ? n : 0);
    gradp_.setSize(pressureGradientForce_ ? n : 0);
    if (n == 0)
    {
        return;
    }
    {
        const interpolationCellPoint<vector> UInterp(U_);
        forAll(cells_, i)
        {
            Ufluid_[i] = UInterp.interpolate(pointAt(x, i), cells_[i]);
            voidageAtParticles_[i] = voidage_[cells_[i]];
        }
    }

    if (fluidTorque_)
    {
        const volVectorField halfVorticity(0.5*fvc::curl(U_));
        const interpolationCellPoint<vector> interp(halfVorticity);
        forAll(cells_, i)
        {
            halfVorticity_[i] = interp.interpolate(pointAt(x, i), cells_[i]);
        }
    }

    if (pressureGradientForce_)
    {
        const volVectorField gradp(fvc::grad(p_));
        const interpolationCellPoint<vector> interp(gradp);
        forAll(cells_, i)
        {
            gradp_[i] = interp.interpolate(pointAt(x, i), cells_[i]);
        }
    }
}


void Foam::demCoupling::exchange()
{
    std::size_t nClipped = 0;
    try
    {
        fpeGuard guard;
        nClipped = scene_->exchange
        (
            int32s(cells_),
            doubles(mesh_.V().field()),
            doubles(voidage_.primitiveFieldRef()),
            doubles(Ksp_.primitiveFieldRef()),
            doubles(KUp_.primitiveFieldRef())
        );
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


void Foam::demCoupling::writeTrack(const scalar t)
{
    if (!trackFile_.valid())
    {
        return;
    }

    const rust::Slice<const double> x = scene_->positions();
    const rust::Slice<const double> v = scene_->velocities();
    const rust::Slice<const double> w = scene_->angular_velocities();
    const rust::Slice<const std::uint64_t> ids = scene_->ids();
    const label n = ids.size();

    // Where each tracked particle was last found; search again only when
    // the scene has removed or reordered particles since
    bool stale = false;
    forAll(trackIds_, k)
    {
        const label slot = trackSlots_[k];
        if
        (
            slot < 0 || slot >= n
         || ids[slot] != std::uint64_t(trackIds_[k])
        )
        {
            stale = true;
        }
    }
    if (stale)
    {
        std::unordered_map<std::uint64_t, label> slotOfId;
        forAll(trackIds_, k)
        {
            slotOfId[std::uint64_t(trackIds_[k])] = -1;
        }
        for (label i = 0; i < n; ++i)
        {
            const auto iter = slotOfId.find(ids[i]);
            if (iter != slotOfId.end())
            {
                iter->second = i;
            }
        }
        forAll(trackIds_, k)
        {
            trackSlots_[k] = slotOfId[std::uint64_t(trackIds_[k])];
        }
    }

    OFstream& os = trackFile_();
    forAll(trackIds_, k)
    {
        const label i = trackSlots_[k];
        if (i < 0)
        {
            continue;   // left the mesh
        }
        os  << t << ' ' << trackIds_[k]
            << ' ' << x[3*i] << ' ' << x[3*i + 1] << ' ' << x[3*i + 2]
            << ' ' << v[3*i] << ' ' << v[3*i + 1] << ' ' << v[3*i + 2]
            << ' ' << w[3*i] << ' ' << w[3*i + 1] << ' ' << w[3*i + 2]
            << nl;
    }
    os.flush();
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
    demTime_(U.mesh().time().value())
{
    // Keep the previous step's voidage for ddt(eps)
    voidage_.oldTime();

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
        return;
    }

    dict_.reset(new IOdictionary(io));
    readSettings();

    if (scene_->size() == 0)
    {
        Info<< "DEM: no particles in constant/demProperties:"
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

    if (isDir(runTime.timePath()/cloud::prefix/"dem"))
    {
        WarningInFunction
            << "the particles start from constant/demProperties, not from "
            << runTime.timeName()/cloud::prefix/"dem"
            << " (restarts are not supported yet)" << endl;
    }

    setWalls();

    // The active models, one log line each
    {
        std::string text;
        {
            fpeGuard guard;
            text = std::string(scene_->describe());
        }
        std::size_t start = 0;
        while (start < text.size())
        {
            std::size_t end = text.find('\n', start);
            if (end == std::string::npos)
            {
                end = text.size();
            }
            Info<< "DEM: " << text.substr(start, end - start).c_str() << nl;
            start = end + 1;
        }
        Info<< endl;
    }

    // Every particle must start inside the mesh
    if (locate())
    {
        const rust::Slice<const double> x = scene_->positions();
        const rust::Slice<const std::uint64_t> ids = scene_->ids();
        forAll(cells_, i)
        {
            if (cells_[i] < 0)
            {
                FatalIOErrorInFunction(dict_())
                    << "particles[" << label(ids[i]) << "]: position "
                    << pointAt(x, i) << " is outside the mesh (bounds "
                    << mesh_.bounds() << ")" << exit(FatalIOError);
            }
        }
    }

    if (coupled_)
    {
        exchange();
        Ksp_.writeOpt() = IOobject::AUTO_WRITE;
        KUp_.writeOpt() = IOobject::AUTO_WRITE;
    }

    // Lagrangian output: the cloud and its fields are written by this
    // object's writeObject, at the same moments as the fluid fields
    cloud_.reset
    (
        new passiveParticleCloud(mesh_, "dem", IDLList<passiveParticle>())
    );
    cloud_->writeOpt() = IOobject::NO_WRITE;

    const auto fieldIO = [this](const word& name)
    {
        return IOobject
        (
            name,
            mesh_.time().timeName(),
            cloud_(),
            IOobject::NO_READ,
            IOobject::AUTO_WRITE
        );
    };
    d_.reset(new IOField<scalar>(fieldIO("d")));
    Up_.reset(new IOField<vector>(fieldIO("U")));
    omega_.reset(new IOField<vector>(fieldIO("omega")));
    writeOpt() = IOobject::AUTO_WRITE;

    if (Pstream::master())
    {
        const fileName dir
        (
            runTime.globalPath()/"postProcessing"/"dem"/runTime.timeName()
        );
        mkDir(dir);
        datFile_.reset(new OFstream(dir/"dem.dat"));
        datFile_().precision(12);
        datFile_()
            << "# Time particles substeps kineticEnergy maxOverlapByD"
            << " contacts wallContacts" << endl;

        if (trackIds_.size())
        {
            trackFile_.reset(new OFstream(dir/"track.dat"));
            trackFile_().precision(12);
            trackFile_()
                << "# Time id x y z Ux Uy Uz omegax omegay omegaz" << endl;
            Info<< "DEM: tracking " << trackIds_.size() << " particle(s) in "
                << (dir/"track.dat").relative(runTime.globalPath()).c_str() << endl;
            writeTrack(demTime_);
        }
    }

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

    // couplingInterval N > 1: at the first fluid step of an interval the
    // particles are advanced over all N steps (to the end time at most);
    // at the other N - 1 steps they are already there and the exchange
    // fields are held. The target time is set from the step's start, so a
    // changed deltaT is caught up at the next DEM call.
    const Time& runTime = mesh_.time();
    const scalar deltaT = runTime.deltaTValue();
    scalar Dt = deltaT;
    scalar tEnd = runTime.value();
    if (couplingInterval_ > 1)
    {
        if (demTime_ > runTime.value() - 0.5*deltaT)
        {
            Info<< "DEM: not evolved (couplingInterval " << couplingInterval_
                << "): particles at t = " << demTime_
                << ", exchange fields held" << endl;
            return;
        }
        tEnd = min
        (
            runTime.value() + (couplingInterval_ - 1)*deltaT,
            runTime.endTime().value()
        );
        tEnd = max(tEnd, runTime.value());
        Dt = tEnd - demTime_;
    }

    if (coupled_)
    {
        interpolateFluid();
    }

    // Empty slices for what the scene does not use
    const vectorField noVectors;
    const scalarField noScalars;
    dem::StepReport r = dem::StepReport();
    try
    {
        fpeGuard guard;
        r = scene_->evolve
        (
            Dt,
            doubles(coupled_ ? Ufluid_ : noVectors),
            doubles(fluidTorque_ ? halfVorticity_ : noVectors),
            doubles(pressureGradientForce_ ? gradp_ : noVectors),
            doubles(coupled_ ? voidageAtParticles_ : noScalars)
        );
    }
    catch (const rust::Error& e)
    {
        FatalErrorInFunction
            << e.what() << exit(FatalError);
    }

    if (locate())
    {
        removeLost();
    }

    if (coupled_)
    {
        exchange();
    }

    demTime_ = tEnd;
    const scalar t = tEnd;
    Info<< "DEM: particles " << label(r.particles)
        << " substeps " << label(r.substeps)
        << " KE " << r.kinetic_energy
        << " maxOverlap/d " << r.max_overlap_by_diameter;
    if (couplingInterval_ > 1)
    {
        Info<< " (evolved by " << Dt << " s to t = " << t << ")";
    }
    Info<< endl;

    writeTrack(t);

    if (datFile_.valid())
    {
        datFile_()
            << t << tab << label(r.particles) << tab << label(r.substeps)
            << tab << r.kinetic_energy << tab << r.max_overlap_by_diameter
            << tab << label(r.contacts) << tab << label(r.wall_contacts)
            << endl;
    }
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


bool Foam::demCoupling::writeObject
(
    IOstream::streamFormat fmt,
    IOstream::versionNumber ver,
    IOstream::compressionType cmp,
    const bool valid
) const
{
    if (!active_)
    {
        return true;
    }

    const rust::Slice<const double> x = scene_->positions();
    const rust::Slice<const double> v = scene_->velocities();
    const rust::Slice<const double> w = scene_->angular_velocities();
    const rust::Slice<const double> d = scene_->diameters();
    const rust::Slice<const std::uint64_t> ids = scene_->ids();
    const label n = cells_.size();

    cloud_->clear();
    IOField<scalar>& dField = d_();
    IOField<vector>& UField = Up_();
    IOField<vector>& omegaField = omega_();
    dField.setSize(n);
    UField.setSize(n);
    omegaField.setSize(n);

    for (label i = 0; i < n; ++i)
    {
        passiveParticle* pPtr = new passiveParticle(mesh_, pointAt(x, i), cells_[i]);
        pPtr->origId() = label(ids[i]);
        cloud_->addParticle(pPtr);

        dField[i] = d[i];
        UField[i] = pointAt(v, i);
        omegaField[i] = pointAt(w, i);
    }

    return cloud_->writeObject(fmt, ver, cmp, valid);
}


// ************************************************************************* //
