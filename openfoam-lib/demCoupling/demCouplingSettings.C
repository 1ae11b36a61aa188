/*---------------------------------------------------------------------------*\
    Part of Foam::demCoupling (demPimpleFoam project, GPL-3.0-or-later, built
    against OpenFOAM v1912); the class is documented in demCoupling.H.

Description
    demCoupling: reading constant/demProperties (and constant/g, the fluid's
    rho and nu, the mesh's empty direction) into the bridge's Settings, and
    building the Rust scene.

    Keywords missing here raise OpenFOAM's FatalIOError, which names the
    file and the keyword; unknown keywords (typos) stop the run naming the
    nearest valid one (checkKeywords, by edit distance); the values are
    validated by the Rust side, whose errors name the keyword too.

\*---------------------------------------------------------------------------*/

#include "demCouplingTools.H"

#include "uniformDimensionedFields.H"
#include "HashSet.H"

#include <vector>

using namespace Foam::demCouplingTools;

// * * * * * * * * * * * * * * * Global Functions  * * * * * * * * * * * * * //

//- Edit distance between two keywords (optimal string alignment: an
//  insertion, deletion, substitution or swap of two neighbouring characters
//  costs 1, so "maen" is nearer "mean" than "min")
Foam::label Foam::demCouplingTools::editDistance
(
    const std::string& a,
    const std::string& b
)
{
    const std::size_t n = a.size(), m = b.size();
    std::vector<std::vector<label>> d(n + 1, std::vector<label>(m + 1, 0));
    for (std::size_t i = 0; i <= n; ++i)
    {
        d[i][0] = label(i);
    }
    for (std::size_t j = 0; j <= m; ++j)
    {
        d[0][j] = label(j);
    }
    for (std::size_t i = 1; i <= n; ++i)
    {
        for (std::size_t j = 1; j <= m; ++j)
        {
            const label cost = (a[i - 1] == b[j - 1] ? 0 : 1);
            d[i][j] = min
            (
                min(d[i - 1][j] + 1, d[i][j - 1] + 1),
                d[i - 1][j - 1] + cost
            );
            if
            (
                i > 1 && j > 1
             && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]
            )
            {
                d[i][j] = min(d[i][j], d[i - 2][j - 2] + 1);
            }
        }
    }
    return d[n][m];
}


//- Every keyword of d (at demProperties path `where`) must be one of
//  `valid`: an unknown one stops the run naming it and the nearest valid
//  one, so that a typo does not run silently with a default
void Foam::demCouplingTools::checkKeywords
(
    const Foam::dictionary& d,
    const std::string& where,
    const std::initializer_list<const char*> valid
)
{
    for (const entry& e : d)
    {
        const word& key = e.keyword();
        bool known = false;
        std::string nearest;
        label best = labelMax;
        for (const char* v : valid)
        {
            if (key == v)
            {
                known = true;
                break;
            }
            const label dist = editDistance(key, v);
            if (dist < best)
            {
                best = dist;
                nearest = v;
            }
        }
        if (!known)
        {
            FatalIOErrorInFunction(d)
                << where.c_str() << key.c_str()
                << ": unknown keyword; did you mean " << where.c_str()
                << nearest.c_str() << "? (valid here:";
            for (const char* v : valid)
            {
                FatalIOError<< ' ' << v;
            }
            FatalIOError<< ')' << exit(FatalIOError);
        }
    }
}



// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace Foam
{
namespace
{

//- particles ( { position (x y z); diameter d; material name; } ... )
rust::Vec<dem::ParticleSettings> readParticles(const dictionary& dict)
{
    // Optional: a scene may start empty and fill by injection
    const List<dictionary> particleDicts
    (
        dict.getOrDefault<List<dictionary>>("particles", List<dictionary>())
    );
    rust::Vec<dem::ParticleSettings> particles;
    particles.reserve(particleDicts.size());
    forAll(particleDicts, i)
    {
        const dictionary& pd = particleDicts[i];
        checkKeywords
        (
            pd,
            "particles[" + std::to_string(i) + "]/",
            {"position", "diameter", "material", "velocity", "angularVelocity"}
        );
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

    return particles;
}

} // End anonymous namespace
} // End namespace Foam


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

void Foam::demCoupling::readCoupling(dem::Settings& s)
{
    const dictionary& dict = dict_();
    const dictionary& couplingDict = dict.subDict("coupling");
    checkKeywords
    (
        couplingDict,
        "coupling/",
        {
            "formulation", "dragModel", "pressureGradientForce",
            "fluidTorque", "minVoidage", "voidageKernel", "kernelDiameters",
            "kernelCellSizes", "undisturbedVelocity"
        }
    );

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

    s.fluid_coupling = coupled_;
    s.drag_model = rustString(dragModel);
    s.formulation = rustString(formulation);
    s.pressure_gradient_force = pressureGradientForce_;
    s.fluid_torque = fluidTorque_;
    s.min_voidage = couplingDict.getOrDefault<scalar>("minVoidage", 0.3);

    // Checked by the Rust side (coupling/formulation must be A or B)
    formulation_ = (formulation == "B" ? B : A);

    readKernel(couplingDict, s);
}


void Foam::demCoupling::readKernel
(
    const dictionary& couplingDict,
    dem::Settings& s
)
{
    // Issue 13 items 2 and 3 (demCouplingKernel.C, src/coupling.rs)
    const word kernel
    (
        couplingDict.getOrDefault<word>("voidageKernel", "none")
    );
    if (kernel != "none" && kernel != "Wendland")
    {
        FatalIOErrorInFunction(couplingDict)
            << "coupling/voidageKernel = " << kernel << ": unknown kernel;"
            << " valid kernels: (none Wendland)" << exit(FatalIOError);
    }
    kernel_ = coupled_ && kernel == "Wendland";
    kernelDiameters_ =
        couplingDict.getOrDefault<scalar>("kernelDiameters", 4);
    kernelCellSizes_ =
        couplingDict.getOrDefault<scalar>("kernelCellSizes", 2);
    if (!(kernelDiameters_ >= 0.5) || !(kernelCellSizes_ >= 0))
    {
        FatalIOErrorInFunction(couplingDict)
            << "coupling/kernelDiameters = " << kernelDiameters_
            << ", kernelCellSizes = " << kernelCellSizes_
            << ": need kernelDiameters >= 0.5 and kernelCellSizes >= 0"
            << exit(FatalIOError);
    }

    // On by default where it beats the kernel alone at every dx/d of
    // cases/settlingSphere/cellSize: 3D with the kernel. In 2D it is allowed
    // (the line force over the depth) but off unless asked for.
    const bool byDefault = kernel_ && mesh_.nGeometricD() == 3;
    const word undisturbed
    (
        couplingDict.getOrDefault<word>
        (
            "undisturbedVelocity",
            byDefault ? "EsmailyHorwitz" : "none"
        )
    );
    undisturbed_ = coupled_ && undisturbed == "EsmailyHorwitz";
    s.undisturbed_velocity = rustString(undisturbed_ ? undisturbed : "none");
    if (undisturbed != "EsmailyHorwitz")
    {
        // An unknown name is the Rust side's error (it names the keyword)
        s.undisturbed_velocity = rustString(undisturbed);
    }
    if (kernel_)
    {
        Info<< "DEM: voidage kernel Wendland C2, R = max("
            << kernelDiameters_ << " d, " << kernelCellSizes_ << " dx)"
            << endl;
    }
    if (undisturbed_)
    {
        Info<< "DEM: undisturbed fluid velocity: Esmaily & Horwitz"
            << (couplingDict.found("undisturbedVelocity") ? "" : " (default)")
            << " (drag on the slip less the particle's own disturbance,"
            << " the kernel average of the regularised Oseenlet"
            << (
                   mesh_.nGeometricD() < 3
                 ? "; 2D: a line force over the depth)"
                 : ")"
               )
            << endl;
    }
}


void Foam::demCoupling::readStepping(dem::Settings& s)
{
    const dictionary& dict = dict_();

    // Default from the bouncingBall sweep: 60 keeps every bounce's restitution
    // within 0.2 %; the seed's 30 gives up to 0.34 % (cases/bouncingBall/README.md)
    s.collision_resolution_steps =
        dict.getOrDefault<scalar>("collisionResolutionSteps", 60);
    // Or the steps picked from a target error (src/contact/impact.rs)
    s.restitution_tolerance =
        dict.getOrDefault<scalar>("restitutionTolerance", 0);
    if
    (
        dict.found("restitutionTolerance")
     && dict.found("collisionResolutionSteps")
    )
    {
        FatalIOErrorInFunction(dict)
            << "collisionResolutionSteps and restitutionTolerance are both"
            << " given: give one (the steps a contact, or the target error"
            << " they are picked from)" << exit(FatalIOError);
    }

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
    // Particles out of every contact's reach take one step (src/scene.rs)
    s.multi_rate = dict.getOrDefault<bool>("multiRate", true);
}


void Foam::demCoupling::readMaterials(dem::Settings& s) const
{
    const dictionary& dict = dict_();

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
        checkKeywords
        (
            md,
            "materials/" + e.keyword() + "/",
            {"density", "youngsModulus", "poissonRatio"}
        );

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
        checkKeywords
        (
            id,
            name + "/",
            {
                "restitution", "friction", "cohesionEnergyDensity",
                "rollingFriction"
            }
        );

        dem::InteractionSettings i = dem::InteractionSettings();
        i.restitution = id.get<scalar>("restitution");
        i.friction = id.get<scalar>("friction");
        i.cohesion_energy_density = id.get<scalar>("cohesionEnergyDensity");
        // Optional: 0 leaves rolling resistance out of the DEM kernel
        i.rolling_friction = id.getOrDefault<scalar>("rollingFriction", 0);
        (name == "pairInteraction" ? s.pair_interaction : s.wall_interaction)
            = i;
    }
}


void Foam::demCoupling::readFluid(dem::Settings& s) const
{
    const Time& runTime = mesh_.time();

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

    if (!coupled_)
    {
        return;
    }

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


void Foam::demCoupling::readOutput(const label nParticles)
{
    const dictionary& dict = dict_();

    // output { track (0 3 7); }: ids are the indices of the particles list
    trackIds_.clear();
    if (!dict.found("output"))
    {
        return;
    }

    const dictionary& outputDict = dict.subDict("output");
    checkKeywords(outputDict, "output/", {"track"});
    trackIds_ = outputDict.getOrDefault<labelList>("track", labelList());
    labelHashSet seen;
    for (const label id : trackIds_)
    {
        if (id < 0 || id >= nParticles)
        {
            FatalIOErrorInFunction(dict)
                << "output/track: id " << id << " is not a particle: the"
                << " ids are the indices 0 to " << nParticles - 1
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


void Foam::demCoupling::readMesh(dem::Settings& s) const
{
    // A 2D mesh has one empty direction (its empty patches' normal): the
    // particles live on the mid-plane and move in it. The empty patches are
    // not walls (setWalls takes wall patches only).
    const Vector<label>& directions = mesh_.geometricD();
    const boundBox& bb = mesh_.bounds();
    vector empty(Zero);
    label nEmpty = 0;
    for (direction d = 0; d < vector::nComponents; ++d)
    {
        if (directions[d] < 0)
        {
            empty[d] = 1;
            s.mid_plane = 0.5*(bb.min()[d] + bb.max()[d]);
            s.mesh_depth = bb.span()[d];
            ++nEmpty;
        }
    }
    if (nEmpty > 1)
    {
        FatalErrorInFunction
            << "a mesh with " << nEmpty << " empty directions: particles need"
            << " a 2D or 3D mesh" << exit(FatalError);
    }
    s.empty_direction = array3(empty);
    if (nEmpty)
    {
        Info<< "DEM: 2D mesh: empty direction " << empty
            << ", particles on the mid-plane at " << s.mid_plane << endl;
    }
}


void Foam::demCoupling::readSettings()
{
    checkKeywords
    (
        dict_(),
        "",
        {
            "FoamFile", "coupling", "collisionResolutionSteps",
            "couplingInterval", "minImpactVelocity", "neighbourSkin",
            "multiRate", "restitutionTolerance",
            "materials", "wallMaterial", "pairInteraction", "wallInteraction",
            "particles", "injection", "output", "startOverlapTolerance",
            "relaxStartOverlaps"
        }
    );

    dem::Settings s = dem::Settings();
    readCoupling(s);
    readStepping(s);
    readMaterials(s);
    readFluid(s);
    readMesh(s);
    gravity_ = vector(s.gravity[0], s.gravity[1], s.gravity[2]);
    const rust::Vec<dem::ParticleSettings> particles(readParticles(dict_()));
    readOutput(label(particles.size()));

    try
    {
        fpeGuard guard;
        rust::Box<dem::Scene> scene = dem::new_scene(s, particles);
        scene_ = scene.into_raw();
    }
    catch (const rust::Error& e)
    {
        FatalIOErrorInFunction(dict_())
            << e.what() << exit(FatalIOError);
    }
}


void Foam::demCoupling::checkStart() const
{
    const dictionary& dict = dict_();
    const rust::Slice<const double> d = scene_->diameters();
    const rust::Slice<const std::uint64_t> ids = scene_->ids();
    const label n = d.size();

    // A particle larger than the domain (its extent in the directions the
    // particles move in) cannot be in it
    const Vector<label>& directions = mesh_.geometricD();
    const vector extent = mesh_.bounds().span();
    scalar smallest = GREAT;
    for (direction k = 0; k < vector::nComponents; ++k)
    {
        if (directions[k] > 0)
        {
            smallest = min(smallest, extent[k]);
        }
    }
    for (label i = 0; i < n; ++i)
    {
        if (d[i] >= smallest)
        {
            FatalIOErrorInFunction(dict)
                << "particles[" << label(ids[i]) << "]/diameter = " << d[i]
                << " m is not smaller than the domain (its smallest extent is "
                << smallest << " m, bounds " << mesh_.bounds() << ")"
                << exit(FatalIOError);
        }
    }

    // The DEM step is the Hertz contact time of the smallest particle over
    // collisionResolutionSteps: name that particle when it is absurdly short
    if (n)
    {
        label iMin = 0;
        for (label i = 1; i < n; ++i)
        {
            if (d[i] < d[iMin])
            {
                iMin = i;
            }
        }
        const scalar h = scene_->substep();
        const scalar deltaT = mesh_.time().deltaTValue();
        if (!(deltaT/h < 1e8))
        {
            FatalIOErrorInFunction(dict)
                << "particles[" << label(ids[iMin]) << "]/diameter = "
                << d[iMin] << " m: its Hertz contact time sets a DEM step of "
                << h << " s, " << deltaT/h << " sub-steps per fluid step"
                << " (deltaT " << deltaT << " s; the limit is 1e8): give a"
                << " diameter of a DEM particle (or a softer youngsModulus"
                << " of its material)" << exit(FatalIOError);
        }
    }

    const scalar tolerance =
        dict.getOrDefault<scalar>("startOverlapTolerance", 0.01);
    if (!(tolerance >= 0))
    {
        FatalIOErrorInFunction(dict)
            << "startOverlapTolerance = " << tolerance << ": must be >= 0"
            << " (the largest overlap accepted at the start, as a fraction"
            << " of the smaller diameter)" << exit(FatalIOError);
    }
    try
    {
        fpeGuard guard;
        // On request, overlaps are moved apart first (velocities kept)
        if (dict.getOrDefault<bool>("relaxStartOverlaps", false))
        {
            Info<< "DEM: "
                << std::string(dem::relax_start_overlaps(*scene_, tolerance))
                    .c_str()
                << endl;
        }
        dem::check_start_overlaps(*scene_, tolerance);
    }
    catch (const rust::Error& e)
    {
        FatalIOErrorInFunction(dict)
            << e.what() << exit(FatalIOError);
    }
}


// ************************************************************************* //
