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
    Foam::divergenceGuard

Description
    Stops a diverging run with a diagnosis instead of a floating-point trap
    (issue 14 item 5; design.md section 6: "Do not rely on the traps").

    Checked after every linear solve (U, p) and at the end of every PIMPLE
    outer iteration:
      - the solve's initial residual (every valid component) is finite and
        at most maxInitialResidual, its final residual finite;
      - the field solved (U, p) is finite in every cell;
      - with coupled particles (dragModel not none): the largest cell
        Courant number, and the largest particle Courant number
        |Up| deltaT / V_cell^(1/3), are at most
        maxCoParticles (a fluid driven by fast particles diverges within a
        few steps once its Courant number runs away; a particle that
        crosses several cells a step drags a fluid that cannot follow).

    The limits are solver controls in system/fvSolution PIMPLE, next to
    nOuterCorrectors (what lets a PIMPLE run go past Co 1), and re-read at
    every time step like the rest of that dictionary:
    \verbatim
    PIMPLE
    {
        maxCoParticles      5;      // default 10 maxCo with adjustTimeStep,
                                    // else 5; coupled particles only
        maxInitialResidual  1e3;    // default 1e3 (residuals are normalised)
    }
    \endverbatim

    On a trip the fields of the last step that passed every check (their
    old-time level: each registered volume field and surfaceScalarField that
    is written, e.g. U, p, phi, k, nut, voidage) are written to that step's
    time folder, so `startFrom latestTime` restarts from a sound state (the
    broken fields of the current step would restart a broken run); then a
    FatalError names the cause, the time, the worst cell (id, centre, |U|,
    Courant number, the particles in it) and the keywords to change.

    While the time step is solved the floating-point traps are off (the
    checks above catch what they would have): a scope object, as
    demCoupling's guard around the Rust calls.

\*---------------------------------------------------------------------------*/

#ifndef divergenceGuard_H
#define divergenceGuard_H

#include "fvCFD.H"
#include "pimpleControl.H"
#include "demCoupling.H"
#include "OFstream.H"

#include <fenv.h>

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                       Class divergenceGuard Declaration
\*---------------------------------------------------------------------------*/

class divergenceGuard
{
public:

    //- The floating-point traps off for a scope, restored with clean flags
    class noTraps
    {
        const int saved_;

    public:

        noTraps()
        :
            saved_(fegetexcept())
        {
            fedisableexcept(FE_ALL_EXCEPT);
        }

        ~noTraps()
        {
            feclearexcept(FE_ALL_EXCEPT);
            if (saved_ > 0)
            {
                feenableexcept(saved_);
            }
        }
    };


private:

    const fvMesh& mesh_;
    const pimpleControl& pimple_;
    const volVectorField& U_;
    const volScalarField& p_;
    const surfaceScalarField& phi_;
    demCoupling& dem_;

    //- Courant-number limit with particles
    scalar maxCo_;

    //- Where maxCo_ came from, for the message
    word maxCoFrom_;

    scalar maxInitialResidual_;

    //- The last time that passed every check
    word goodTimeName_;
    label goodTimeIndex_;


    // Private Member Functions

        static bool finite(const scalar x)
        {
            return std::isfinite(x);
        }

        template<class Type>
        static bool finite(const Type& x)
        {
            for (direction i = 0; i < pTraits<Type>::nComponents; ++i)
            {
                if (!std::isfinite(component(x, i)))
                {
                    return false;
                }
            }
            return true;
        }

        //- The first cell where f is not finite; -1 if none
        template<class Type>
        static label firstNonFinite
        (
            const GeometricField<Type, fvPatchField, volMesh>& f
        )
        {
            forAll(f, celli)
            {
                if (!finite(f[celli]))
                {
                    return celli;
                }
            }
            return -1;
        }

        //- Cell Courant numbers, 0.5 sum|phi|/V deltaT (CourantNo.H)
        tmp<scalarField> Co(const surfaceScalarField& phi) const
        {
            tmp<scalarField> tCo
            (
                0.5*fvc::surfaceSum(mag(phi))().primitiveField()
               /mesh_.V().field()*mesh_.time().deltaTValue()
            );
            return tCo;
        }

        tmp<scalarField> Co() const
        {
            return Co(phi_);
        }

        //- The cell of the largest Courant number (non-finite first)
        label worstCell(scalar& CoMax) const
        {
            const scalarField Co(this->Co());
            label worst = 0;
            CoMax = -1;
            forAll(Co, celli)
            {
                if (!finite(Co[celli]))
                {
                    CoMax = Co[celli];
                    return celli;
                }
                if (Co[celli] > CoMax)
                {
                    CoMax = Co[celli];
                    worst = celli;
                }
            }
            return worst;
        }

        //- Write the old-time level of every written field of type GeoField
        //  to the last good time's folder; returns how many
        template<class GeoField>
        label writeOldTimes(wordList& names) const
        {
            label n = 0;
            const label now = mesh_.time().timeIndex();
            for (const word& name : mesh_.sortedNames<GeoField>())
            {
                const GeoField& f = mesh_.lookupObject<GeoField>(name);
                if
                (
                    name.ends_with("_0")
                 || f.writeOpt() != IOobject::AUTO_WRITE
                 || (f.timeIndex() == now && f.nOldTimes() == 0)
                )
                {
                    continue;
                }
                // Changed in this step: its old-time level is the good
                // one; not changed yet: the field itself
                GeoField good
                (
                    IOobject
                    (
                        name,
                        goodTimeName_,
                        mesh_,
                        IOobject::NO_READ,
                        IOobject::NO_WRITE,
                        false
                    ),
                    f.timeIndex() == now ? f.oldTime() : f
                );
                // Written by hand: regIOobject::write() moves the instance
                // to the current time
                const Time& runTime = mesh_.time();
                mkDir(runTime.path()/goodTimeName_);
                OFstream os
                (
                    runTime.path()/goodTimeName_/name,
                    runTime.writeFormat(),
                    IOstream::currentVersion,
                    runTime.writeCompression()
                );
                good.writeHeader(os);
                good.writeData(os);
                IOobject::writeEndDivider(os);
                names.append(name);
                ++n;
            }
            return n;
        }

        //- Keep the old-time level of every written field of type GeoField
        template<class GeoField>
        void storeOldTimes() const
        {
            for (const word& name : mesh_.sortedNames<GeoField>())
            {
                const GeoField& f = mesh_.lookupObject<GeoField>(name);
                if
                (
                    !name.ends_with("_0")
                 && f.writeOpt() == IOobject::AUTO_WRITE
                )
                {
                    f.oldTime();
                }
            }
        }

public:

        //- Write the last good state (unless it is on disk already) and
        //  say where it is, for a diagnosis (also when the DEM stops a step)
        string saveLastGood() const
        {
            const Time& runTime = mesh_.time();
            // The last good state: not the start time's folder (the case's
            // own input) nor a folder runTime.write() wrote already
            string saved;
            // The DEM's state is written at write times only (demCoupling,
            // <time>/uniform/dem/state)
            bool demSaved = true;
            if (goodTimeIndex_ == runTime.startTimeIndex())
            {
                saved =
                    "the last good state is the start time's folder "
                  + goodTimeName_ + "/ (the first step failed)";
            }
            else if (isDir(runTime.path()/goodTimeName_))
            {
                saved =
                    "the last good state, t = " + goodTimeName_
                  + ", was written at its write time: restart from "
                  + goodTimeName_ + "/";
            }
            else
            {
                demSaved = false;
                wordList names;
                writeOldTimes<volScalarField>(names);
                writeOldTimes<volVectorField>(names);
                writeOldTimes<volSymmTensorField>(names);
                writeOldTimes<volTensorField>(names);
                writeOldTimes<surfaceScalarField>(names);
                if (dem_.writeGoodState(goodTimeName_))
                {
                    names.append("uniform/dem/state");
                    demSaved = true;
                }
                OStringStream os;
                os  << "the last good state, t = " << goodTimeName_
                    << ", is written to " << goodTimeName_ << "/ "
                    << flatOutput(names) << " for a restart"
                    << " (startFrom latestTime)";
                saved = os.str();
            }
            if (dem_.active() && !demSaved)
            {
                saved +=
                    "; the particles restart from constant/demProperties"
                    " (the DEM's state is kept at write times only: restart"
                    " from the last write time to resume them)";
            }

            return saved;
        }


private:

        //- Write the last good state and stop
        void trip
        (
            const string& cause,
            const label celli,
            const bool nonFinite,
            const bool courant = false
        ) const
        {
            const Time& runTime = mesh_.time();

            scalar CoMax = 0;
            worstCell(CoMax);

            const string saved(saveLastGood());

            // The worst cell: the cell of the largest Courant number, of
            // this step if its fluxes are finite, else of the last good one
            OStringStream cell;
            if (celli >= 0)
            {
                cell<< "    first non-finite value in cell " << celli << " at "
                    << mesh_.C()[celli] << nl;
            }
            // (U may be broken where the fluxes are not yet)
            const bool now = !nonFinite && finite(CoMax);
            const scalarField Co(now ? this->Co() : this->Co(phi_.oldTime()));
            const volVectorField& U = now ? U_ : U_.oldTime();
            // A Courant trip: the cell of the largest Courant number; any
            // other: the fastest fluid (the fluxes may not have caught up
            // with U yet, e.g. in the first momentum predictor)
            label worst = 0;
            forAll(Co, i)
            {
                if
                (
                    courant
                  ? Co[i] > Co[worst]
                  : magSqr(U[i]) > magSqr(U[worst])
                )
                {
                    worst = i;
                }
            }
            cell<< "    worst cell " << worst << " at " << mesh_.C()[worst]
                << (now ? "" : " (at the last good step)")
                << ": Courant number " << Co[worst] << ", |U| "
                << mag(U[worst]) << " m/s";
            if (dem_.active())
            {
                cell<< ", " << dem_.particlesInCell(worst).c_str()
                    << (now ? "" : " now") << nl
                    << "    fastest particle: "
                    << dem_.fastestParticle().c_str();
            }

            OStringStream change;
            change
                << "deltaT (system/controlDict; or adjustTimeStep yes with"
                << " maxCo)";
            if (dem_.active())
            {
                change
                    << ", couplingInterval and collisionResolutionSteps"
                    << " (constant/demProperties), the particles' velocity"
                    << " and youngsModulus";
            }
            else
            {
                change
                    << ", the schemes (system/fvSchemes) and the relaxation"
                    << " (system/fvSolution)";
            }
            if (!nonFinite)
            {
                change
                    << "; or raise the limit (system/fvSolution PIMPLE)";
            }

            FatalErrorInFunction
                << (
                       courant
                     ? "stopped before the flow diverges"
                     : "the flow diverged"
                   )
                << " at t = " << runTime.timeName()
                << " (time step " << runTime.timeIndex() << ", deltaT "
                << runTime.deltaTValue() << "): " << cause.c_str() << nl
                << cell.str().c_str() << nl
                << "    " << saved.c_str() << nl
                << "    change: " << change.str().c_str()
                << exit(FatalError);
        }


public:

    // Constructors

        divergenceGuard
        (
            const fvMesh& mesh,
            const pimpleControl& pimple,
            const volVectorField& U,
            const volScalarField& p,
            const surfaceScalarField& phi,
            demCoupling& dem
        )
        :
            mesh_(mesh),
            pimple_(pimple),
            U_(U),
            p_(p),
            phi_(phi),
            dem_(dem),
            maxCo_(5),
            maxCoFrom_("default"),
            maxInitialResidual_(1e3),
            goodTimeName_(mesh.time().timeName()),
            goodTimeIndex_(mesh.time().timeIndex())
        {
            dem_.keepGoodState();
            // Old-time levels are kept from here on (one copy of each
            // written field; GeometricField writes a _0 only from the
            // second level, so the output is unchanged)
            storeOldTimes<volScalarField>();
            storeOldTimes<volVectorField>();
            storeOldTimes<volSymmTensorField>();
            storeOldTimes<volTensorField>();
            storeOldTimes<surfaceScalarField>();
        }


    // Member Functions

        //- Re-read the limits (each time step, after readDyMControls.H)
        void read(const bool adjustTimeStep, const scalar maxCo)
        {
            const dictionary& dict = pimple_.dict();
            maxCo_ = adjustTimeStep ? 10*maxCo : 5;
            maxCoFrom_ =
                adjustTimeStep
              ? "default 10 maxCo, system/controlDict"
              : "default";
            if (dict.readIfPresent("maxCoParticles", maxCo_))
            {
                maxCoFrom_ = "system/fvSolution PIMPLE maxCoParticles";
            }
            maxInitialResidual_ =
                dict.getOrDefault<scalar>("maxInitialResidual", 1e3);
        }

        //- After a linear solve of psi
        template<class Type>
        void check
        (
            const SolverPerformance<Type>& sp,
            const GeometricField<Type, fvPatchField, volMesh>& psi
        ) const
        {
            const Type r0 = sp.initialResidual();
            const Type r1 = sp.finalResidual();
            const auto valid = mesh_.validComponents<Type>();
            for (direction i = 0; i < pTraits<Type>::nComponents; ++i)
            {
                if (component(valid, i) == -1)
                {
                    continue;
                }
                const scalar ri = component(r0, i);
                if (!finite(ri) || !finite(component(r1, i)))
                {
                    trip
                    (
                        "the residual of " + sp.fieldName()
                      + word(pTraits<Type>::componentNames[i])
                      + " is not finite",
                        firstNonFinite(psi),
                        true
                    );
                }
                if (ri > maxInitialResidual_)
                {
                    OStringStream os;
                    os  << "the initial residual of " << sp.fieldName()
                        << pTraits<Type>::componentNames[i] << " is " << ri
                        << ", above maxInitialResidual "
                        << maxInitialResidual_
                        << " (system/fvSolution PIMPLE)";
                    trip(os.str(), -1, false);
                }
            }
            const label bad = firstNonFinite(psi);
            if (bad >= 0)
            {
                trip(psi.name() + " is not finite", bad, true);
            }
        }

        //- At the end of a PIMPLE outer iteration
        void check() const
        {
            label bad = firstNonFinite(U_);
            if (bad >= 0)
            {
                trip("U is not finite", bad, true);
            }
            bad = firstNonFinite(p_);
            if (bad >= 0)
            {
                trip("p is not finite", bad, true);
            }
            // Only when the fluid sees the particles: a DEM-only run leaves
            // the fluid pimpleFoam's, at any Courant number
            if (dem_.coupled())
            {
                scalar CoMax = 0;
                const label celli = worstCell(CoMax);
                if (!(CoMax <= maxCo_))
                {
                    OStringStream os;
                    os  << "the Courant number is " << CoMax
                        << " in cell " << celli << ", above maxCoParticles "
                        << maxCo_ << " (" << maxCoFrom_.c_str() << ")";
                    trip(os.str(), -1, !finite(CoMax), true);
                }

                // A particle that crosses more than maxCoParticles cells a
                // step: the fluid it drags cannot follow (locate, exchange)
                label id = -1;
                const scalar CoP =
                    dem_.particleCourant(mesh_.time().deltaTValue(), id);
                if (!(CoP <= maxCo_))
                {
                    OStringStream os;
                    os  << "the particle Courant number |Up| deltaT/V^(1/3)"
                        << " of particles[" << id << "] is " << CoP
                        << ", above maxCoParticles " << maxCo_ << " ("
                        << maxCoFrom_.c_str() << ")";
                    trip(os.str(), -1, !finite(CoP), true);
                }
            }
        }

        //- The step passed: its state is the last good one
        void accept()
        {
            const Time& runTime = mesh_.time();
            goodTimeName_ = runTime.timeName();
            goodTimeIndex_ = runTime.timeIndex();
            dem_.keepGoodState();
        }
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
