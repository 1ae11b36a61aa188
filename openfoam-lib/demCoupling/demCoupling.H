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

Class
    Foam::demCoupling

Description
    The particles of a CFD-DEM run, as the fluid solver sees them.

    The particle physics (contacts, walls, drag, sub-stepping) lives in the
    Rust crate `dem` behind the cxx bridge src/bridge.rs; this class is the
    only C++ that knows Rust exists (design.md section 1).  It does what
    OpenFOAM does best and nothing else:
      - reads constant/demProperties (plus constant/g and rho, nu from
        constant/transportProperties) into the bridge's Settings;
      - hands the wall patches to the DEM once, as triangles;
      - locates the particles in cells (previous cell, its face neighbours,
        then the mesh octree), writing each particle's cell into the scene,
        which removes those that left the mesh;
      - interpolates U (and curl(U)/2, grad(p) when asked) at the particles;
      - turns the DEM's per-cell sums into the fields the fluid needs:
        voidage eps, Ksp = K/rho_f [1/s] and KUp = K Up/rho_f [m/s^2]
        (design.md sections 4.1, 4.2);
      - hands each injector's patch to the DEM once, as triangles with
        outward normals; the DEM injects the particles due each step;
      - counts each particle that left the mesh by the open patch its path
        crossed (a particle beyond a wall stops the run) and checks the
        bookkeeping injected = in the system + left + lost every step;
      - writes the particles in OpenFOAM's lagrangian format (cloud "dem":
        d, U, omega, origId, aggregateId, material) whenever
        runTime.write() writes, plus one row of
        postProcessing/dem/<startTime>/dem.dat and of particles.dat (the
        bookkeeping, aggregates, wall deposits) and one log line a step;
      - writes the DEM's whole state to <time>/uniform/dem/state at each
        write and resumes from it when the run starts at that time
        (demCouplingRestart.C): a resumed run repeats the uninterrupted one.

    On a 2D mesh (one empty direction, geometricD) the particles live on the
    mid-plane and move in it: the DEM does no work across it.

    Without constant/demProperties, or with no particles and no injection,
    it does no work: eps = 1, Ksp = 0, KUp = 0 and ddtVoidage() = 0, so the
    solver reduces to pimpleFoam bit for bit.

    demProperties (annotated in cases/settlingSphere/constant/demProperties):
    \verbatim
    coupling
    {
        formulation           A;      // A (default, fluid carries eps grad p) | B
        dragModel             SchillerNaumann;  // none | SchillerNaumann | ErgunWenYu
        pressureGradientForce on;     // optional, default on
        fluidTorque           on;     // optional, default on
        minVoidage            0.3;    // optional, default 0.3
    }
    collisionResolutionSteps 30;      // optional, default 60; or instead
    // restitutionTolerance  1e-3;    // the fewest steps a contact that give
                                      // the restitution within this relative
                                      // error at any entry phase (dry contact)
    couplingInterval         1;       // optional, default 1 (fluid steps per DEM call)
    minImpactVelocity        0.1;     // optional, default 0.1 m/s
    neighbourSkin            0.5;     // optional, default 0.5
    multiRate                on;      // optional, default on: particles out of
                                      // every contact's reach in a fluid step
                                      // take one step, the others the fine ones
    startOverlapTolerance    0.01;    // optional, default 0.01: the largest
                                      // overlap (pair or wall) accepted at the
                                      // start, as a fraction of the smaller d
    relaxStartOverlaps       no;      // optional, default no: yes moves the
                                      // particles that overlap beyond it apart
                                      // (and out of the walls) before the start
    materials      { glass { density 2500; youngsModulus 5e6; poissonRatio 0.45; } }
    wallMaterial   glass;
    pairInteraction { restitution 0.5; friction 0.5; cohesionEnergyDensity 0; }
    wallInteraction { restitution 0.5; friction 0.3; cohesionEnergyDensity 0; }
    // optional in either: rollingFriction 0.05; (mu_r, default 0 = none)
    // wallInteraction restitution 0: the adhesive wall (perfectly inelastic,
    // over-damped Hertz with the wall's cohesion; src/contact/hertz.rs)
    particles       // optional (default empty: injection only)
    (
        { position (0.005 0.045 0.005); diameter 1e-4; material glass; }
    );
    injection       // optional: one entry per injector (src/injection/)
    {
        top
        {
            patch       top;        // not a wall or empty patch
            start       0.1;        // s
            end         1.0;        // s; or duration 0.9; neither: no end
            rate        250;        // particles/s: floor(rate (t - start))
            velocity    (0 0 0);    // optional, default 0
            material    glass;
            seed        1;          // >= 0, the injector's random stream
            sizeDistribution        // type fixed: diameter; uniform: min,
            {                       // max; normal, logNormal: mean,
                type    normal;     // standardDeviation (of d), min, max
                mean    10e-6; standardDeviation 5e-6; min 5e-6; max 20e-6;
            }
        }
    }
    output
    {
        track (0);      // optional: ids (indices of particles) for track.dat
    }
    \endverbatim

    couplingInterval N: the DEM is evolved once every N fluid steps, by N dt,
    at the first fluid step of each interval (the particles lead the fluid,
    as in CFDEMcoupling); the voidage and exchange fields are held over the
    N fluid steps, so d(eps)/dt acts in the first of them.

    postProcessing/dem/<startTime>/particles.dat, one row a DEM step: Time,
    injected (cumulative), inSystem, left_<patch> for each open patch
    (cumulative), lost, aggregates (groups of two or more particles in
    contact), aggregateParticles, meanAggregateSize, largestAggregate,
    wallTouching, and for each wall patch <patch>_touching, _upper and
    _lower: a touching particle is on the wall patch of its nearest face
    centre, in the upper half when (x - centroid) . (-g) > 0 (centroid: the
    patch's area-weighted face centre), else in the lower.

SourceFiles
    demCoupling.C           the coupled step: locate, interpolate, advance,
                            exchange
    demCouplingSettings.C   demProperties into the bridge's Settings
    demCouplingWalls.C      the wall patches as triangles
    demCouplingOutput.C     log, dem.dat, track.dat, the lagrangian cloud
    demCouplingInjection.C  injectors, open patches, exits, bookkeeping,
                            particles.dat
    demCouplingRestart.C    the restart state, <time>/uniform/dem/state
    demCouplingTools.H      cxx headers, FPE guard, slices (sources only)

\*---------------------------------------------------------------------------*/

#ifndef demCoupling_H
#define demCoupling_H

#include "volFields.H"
#include "IOdictionary.H"
#include "IOField.H"
#include "OFstream.H"
#include "autoPtr.H"
#include "FixedList.H"
#include "boundBox.H"

#include <functional>
#include <cstdint>
#include <vector>

// The Rust scene stays opaque here, so the solver never sees a Rust header
namespace dem
{
    struct Scene;
    struct Settings;
    struct StepReport;
}

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

class passiveParticleCloud;
class meshSearch;

/*---------------------------------------------------------------------------*\
                         Class demCoupling Declaration
\*---------------------------------------------------------------------------*/

class demCoupling
:
    public regIOobject
{
public:

    //- The fluid equations (design.md section 4.1)
    enum formulationType
    {
        A,      //!< the fluid carries eps grad p (the seed, CFDEM model A)
        B       //!< the fluid carries grad p (DPMFoam, CFDEM model B)
    };


private:

    // Private data

        const fvMesh& mesh_;

        //- Fluid velocity and kinematic pressure p/rho_f
        const volVectorField& U_;
        const volScalarField& p_;

        //- constant/demProperties, when present
        autoPtr<IOdictionary> dict_;

        //- The Rust scene (owned; released in the destructor)
        //- Writes the last good state when the DEM stops a step (onFailure)
        std::function<std::string()> saveLastGood_;

        dem::Scene* scene_;

        //- Particles are present: locate, interpolate, evolve, write
        bool active_;

        //- dragModel != none: the fluid sees the particles and vice versa
        bool coupled_;

        formulationType formulation_;
        bool pressureGradientForce_;
        bool fluidTorque_;

        //- Fluid volume fraction [-], written
        volScalarField voidage_;

        //- Exchange coefficient K/rho_f [1/s]
        volScalarField Ksp_;

        //- Exchange momentum K Up/rho_f [m/s^2]
        volVectorField KUp_;

        //- Fluid quantities at the particles, handed to Rust as slices
        vectorField Ufluid_;
        vectorField halfVorticity_;
        vectorField gradp_;
        scalarField voidageAtParticles_;

        // The kernel (demCouplingKernel.C): coupling { voidageKernel, ... }

            //- voidageKernel Wendland: volume and exchange spread over the
            //  cells within kernelRadius_ (otherwise: the host cell)
            bool kernel_ = false;

            //- R_i >= kernelDiameters d_i
            scalar kernelDiameters_ = 4;

            //- R_i >= kernelCellSizes dx_i
            scalar kernelCellSizes_ = 2;

            //- undisturbedVelocity EsmailyHorwitz: R_i and dx_i to the DEM
            bool undisturbed_ = false;

            //- reportSpread has run (once, the first spreading with
            //  particles)
            bool spreadReported_ = false;

            //- Per particle: kernel radius R_i and host cell size dx_i [m]
            scalarField kernelRadius_;
            scalarField cellSize_;

            //- Particle i's cells and weights: k in
            //  kernelOffsets_[i] ... kernelOffsets_[i+1] - 1
            std::vector<std::uint32_t> kernelOffsets_;
            std::vector<std::int32_t> kernelCells_;
            std::vector<double> kernelWeights_;

            //- Cell bounding boxes, marks of the walk, the 2D mesh's empty
            //  direction (-1 in 3D) and depth
            List<boundBox> cellBb_;
            labelList visited_;
            label emptyDirection_ = -1;
            scalar kernelDepth_ = 0;

        //- Particles removed because they left the mesh, since start
        label nLost_;

        //- The DEM is evolved once every couplingInterval_ fluid steps
        label couplingInterval_;

        //- The time the particles have been advanced to
        scalar demTime_;

        //- postProcessing/dem/<startTime>/dem.dat
        autoPtr<OFstream> datFile_;

        //- Ids (global, the indices of the initial particles list) written
        //  to track.dat
        labelList trackIds_;

        //- postProcessing/dem/<startTime>/track.dat (with output/track)
        autoPtr<OFstream> trackFile_;

        //- Lagrangian output, refilled from the scene at each write
        mutable autoPtr<passiveParticleCloud> cloud_;
        mutable autoPtr<IOField<scalar>> d_;
        mutable autoPtr<IOField<vector>> Up_;
        mutable autoPtr<IOField<vector>> omega_;
        mutable autoPtr<IOField<label>> aggregateId_;
        mutable autoPtr<IOField<label>> material_;

        //- Injectors are present (particles may come later)
        bool injecting_;

        //- The patches particles may leave through (types patch,
        //  symmetryPlane, symmetry), and the wall patches
        labelList openPatches_;
        labelList wallPatches_;

        //- Each wall patch's area-weighted centroid (upper/lower halves)
        pointField wallCentroids_;

        //- Gravity, m/s^2 (upper: against it)
        vector gravity_;

        //- The particles' positions at the start of the step (the last
        //  located ones), to find the boundary face a leaving one crossed
        pointField x0_;

        //- Boundary octree for the exits, built at the first exit
        mutable autoPtr<meshSearch> search_;

        //- postProcessing/dem/<startTime>/particles.dat
        autoPtr<OFstream> particlesFile_;

        //- Wall-clock seconds spent in the coupled step since start, by
        //  part: interpolation, DEM advance, injection, location (with the
        //  exits), exchange fields (averaging), output; logged at the end
        FixedList<double, 6> wallTime_;


    // Private Member Functions

        // Settings (demCouplingSettings.C)

            //- Read constant/demProperties if present; false without it
            bool readProperties();

            //- Read demProperties (and g, transportProperties), build the
            //  scene
            void readSettings();

            //- coupling { ... }: drag model, formulation, fluid forces
            void readCoupling(dem::Settings& s);

            //- coupling { undisturbedVelocity, voidageKernel, ... }
            void readKernel(const dictionary& couplingDict, dem::Settings& s);

            //- collisionResolutionSteps, couplingInterval, ...
            void readStepping(dem::Settings& s);

            //- materials, wallMaterial, pairInteraction, wallInteraction
            void readMaterials(dem::Settings& s) const;

            //- constant/g; rho and mu from transportProperties when coupled
            void readFluid(dem::Settings& s) const;

            //- The empty direction and mid-plane of a 2D mesh
            void readMesh(dem::Settings& s) const;

            //- output { track (...); }
            void readOutput(const label nParticles);

            //- Refuse a start the DEM cannot run (after the walls; not on a
            //  restart): a particle not smaller than the domain, one so small
            //  its DEM step is absurd, overlaps beyond startOverlapTolerance
            void checkStart() const;


        // Injection and exits (demCouplingInjection.C)

            //- injection { <name> { patch ..; ... } }: one injector each,
            //  its patch handed over as triangles; true if any
            bool setInjectors();

            //- The open and wall patches, the wall centroids; logged
            void findPatches();

            //- The boundary patch the path x0 -> x of a particle that has
            //  left the mesh crossed; -1 if none is found
            label exitPatch(const point& x0, const point& x) const;

            //- Count the particles without a cell by the patch they left
            //  through (FatalError through a wall), then remove them
            void leave(const label n0, const scalar t);

            //- Check injected = in the system + left + lost (FatalError)
            void checkBookkeeping(const scalar t) const;

            //- One particles.dat row
            void writeParticles(const scalar t);


        // Restart (demCouplingRestart.C)

            //- <time>/uniform/dem/state of the current time
            fileName statePath() const;

            //- Resume the scene from the current time's state, if written
            //  (after the injectors, before the walls); false if none.
            //  FatalError when the time has a cloud but no state.
            bool restoreState();

            //- Write the scene's whole state (at each write time)
            void writeState() const;

            //- Write a state text to path (via path.tmp, renamed)
            void writeStateText
            (
                const fileName& path,
                const std::string& text
            ) const;


        // Walls (demCouplingWalls.C)

            //- Hand the wall patches' faces to the DEM as triangles
            void setWalls();


        // The coupled step (demCoupling.C)

            //- Whether the DEM is evolved at this fluid step, by Dt to tEnd
            //  (couplingInterval)
            bool due(scalar& Dt, scalar& tEnd) const;

            //- p within round-off of celli's face planes (a convex cell)
            bool onCellBoundary(const point& p, const label celli) const;

            //- The cell holding p, starting from hint (may be -1); -1 outside
            label findCell(const point& p, const label hint) const;

            //- Locate all particles from their previous cells, in the
            //  scene; returns how many have no cell
            label locate();

            //- Stop if a particle has no cell (at start)
            void checkInMesh() const;

            //- Remove the particles without a cell
            void removeLost();

            //- Fluid velocity (vorticity, pressure gradient) at the particles
            void interpolateFluid();

            //- Advance the particles by Dt
            dem::StepReport advance(const scalar Dt);

            //- Per-cell voidage and exchange fields from the scene
            void exchange();


        // The kernel (demCouplingKernel.C)

            //- Cell bounding boxes and the empty direction, once
            void setKernelMesh();

            //- Size of cell celli: V^(1/3), in 2D (V/depth)^(1/2)
            scalar cellSize(const label celli) const;

            //- Log the kernel radii; report (with undisturbedVelocity) or
            //  warn of (without) particles thicker than a 2D mesh's depth
            void reportSpread() const;

            //- Integral over cell celli of the kernel of radius R at x
            scalar kernelWeight
            (
                const label celli,
                const point& x,
                const scalar R
            ) const;

            //- Each particle's cells and weights at its current position
            //  (and R_i, dx_i)
            void spreadParticles();

            //- Kernel average of a cell field at particle i
            template<class Type>
            Type kernelAverage
            (
                const GeometricField<Type, fvPatchField, volMesh>& f,
                const label i
            ) const;


        // Output (demCouplingOutput.C)

            //- The active models, one log line each
            void logModels() const;

            //- The lagrangian cloud and its fields, dem.dat and track.dat
            void createOutput();

            //- One log line, one dem.dat row and the track rows of a step
            void report(const dem::StepReport& r, const scalar Dt, const scalar t);

            //- One track.dat row per tracked particle still in the scene
            void writeTrack(const scalar t);

        //- No copy construct
        demCoupling(const demCoupling&) = delete;

        //- No copy assignment
        void operator=(const demCoupling&) = delete;


public:

    //- Runtime type information
    TypeName("demCoupling");


    // Constructors

        //- Construct from the fluid velocity and kinematic pressure;
        //  reads constant/demProperties if present
        demCoupling(const volVectorField& U, const volScalarField& p);


    //- Destructor
    virtual ~demCoupling();


    // Member Functions

        //- Particles present (false: single-phase, the DEM does no work)
        bool active() const
        {
            return active_;
        }

        //- The fluid sees the particles (dragModel != none)
        bool coupled() const
        {
            return active_ && coupled_;
        }

        //- The fluid equations to solve
        formulationType formulation() const
        {
            return formulation_;
        }

        //- Advance the particles over the current fluid time step (with
        //  couplingInterval N > 1: over the next N steps, at the first of
        //  them, and nothing at the others), then update voidage, Ksp and
        //  KUp; call after ++runTime
        void evolve();

        //- Fluid steps per DEM call
        label couplingInterval() const
        {
            return couplingInterval_;
        }

        //- Fluid volume fraction eps [-]
        const volScalarField& voidage() const
        {
            return voidage_;
        }

        //- Implicit exchange coefficient K/rho_f [1/s]
        const volScalarField& Ksp() const
        {
            return Ksp_;
        }

        //- Explicit exchange source K Up/rho_f [m/s^2]
        const volVectorField& KUp() const
        {
            return KUp_;
        }

        //- d(eps)/dt, the source of the pressure equation; exactly zero
        //  when the fluid does not see particles
        tmp<volScalarField> ddtVoidage() const;

        //- The particles in cell celli (id, diameter, speed), for a
        //  diagnosis (the solver's divergence guard)
        string particlesInCell(const label celli) const;

        //- The fastest particle (id, position, cell, speed), for a diagnosis
        string fastestParticle() const;

        //- What to call when the DEM stops a step, before the FatalError:
        //  the solver's divergence guard writes the last good state and
        //  says where (its text ends the message)
        void onFailure(const std::function<std::string()>& saveLastGood)
        {
            saveLastGood_ = saveLastGood;
        }

        //- Keep the particles' state as the last good one (the solver's
        //  divergence guard, after each step that passed its checks): a
        //  copy in memory, nothing written
        void keepGoodState();

        //- Write the kept state to <timeName>/uniform/dem/state, the
        //  restart file of that time; false if none was kept
        bool writeGoodState(const word& timeName) const;

        //- The largest particle Courant number |Up| deltaT / V_cell^(1/3)
        //  and the particle's global id (-1 without particles)
        scalar particleCourant(const scalar deltaT, label& id) const;


    // Write

        //- Writes the particles (cloud "dem") whenever runTime.write() does
        virtual bool writeObject
        (
            IOstream::streamFormat fmt,
            IOstream::versionNumber ver,
            IOstream::compressionType cmp,
            const bool valid
        ) const;

        //- Nothing of its own to write
        virtual bool writeData(Ostream&) const
        {
            return true;
        }
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
