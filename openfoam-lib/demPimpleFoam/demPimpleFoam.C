/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | OpenFOAM: The Open Source CFD Toolbox
   \\    /   O peration     |
    \\  /    A nd           | www.openfoam.com
     \\/     M anipulation  |
-------------------------------------------------------------------------------
    Copyright (C) 2011-2017 OpenFOAM Foundation
    Copyright (C) 2019 OpenCFD Ltd.
-------------------------------------------------------------------------------
License
    This file is part of OpenFOAM.

    OpenFOAM is free software: you can redistribute it and/or modify it
    under the terms of the GNU General Public License as published by
    the Free Software Foundation, either version 3 of the License, or
    (at your option) any later version.

    OpenFOAM is distributed in the hope that it will be useful, but WITHOUT
    ANY WARRANTY; without even the implied warranty of MERCHANTABILITY or
    FITNESS FOR A PARTICULAR PURPOSE.  See the GNU General Public License
    for more details.

    You should have received a copy of the GNU General Public License
    along with OpenFOAM.  If not, see <http://www.gnu.org/licenses/>.

Application
    demPimpleFoam

Group
    grpIncompressibleSolvers

Description
    pimpleFoam (v1912) with particles: the volume-averaged equations of an
    incompressible fluid coupled to a discrete-element model (the Rust crate
    `dem`, through the demCoupling library; design.md section 4.1).

    \heading Solver details
    The solver uses the PIMPLE (merged PISO-SIMPLE) algorithm to solve the
    continuity equation:

        \f[
            \ddt{\epsilon} + \div \left( \epsilon \vec{U} \right) = 0
        \f]

    and momentum equation:

        \f[
            \ddt{\epsilon \vec{U}} + \div \left( \phi_\epsilon \vec{U} \right)
          - \div \left( \epsilon \nu_{eff} \grad \vec{U} \right)
          = - \epsilon^a \grad p + K_{sp} (\vec{U}_p - \vec{U}) + \vec{S}_U
        \f]

    with a = 1 in formulation A (the default) and a = 0 in formulation B
    (DPMFoam's); phi_eps is the face flux of eps U (the solver's phi).

    Where:
    \vartable
        \vec{U} | Velocity
        p       | Kinematic pressure p/rho_f (gravity absorbed)
        \epsilon | Voidage (fluid volume fraction), from the particles
        K_{sp}  | Exchange coefficient K/rho_f [1/s], from the particles
        \vec{U}_p | Particle velocity averaged with K in each cell
        \vec{S}_U | Momentum source
    \endvartable

    Without particles (no constant/demProperties, or an empty particle
    list) eps = 1 and K_sp = 0 and every term is pimpleFoam's, operator for
    operator: residuals and fields are bit-identical (cases/singlePhase).

    Sub-models include:
    - turbulence modelling, i.e. laminar, RAS or LES
    - run-time selectable MRF and finite volume options, e.g. explicit porosity

    \heading Required fields
    \plaintable
        U       | Velocity [m/s]
        p       | Kinematic pressure, p/rho [m2/s2]
        \<turbulence fields\> | As required by user selection
    \endplaintable

Note
   The motion frequency of this solver can be influenced by the presence
   of "updateControl" and "updateInterval" in the dynamicMeshDict.

\*---------------------------------------------------------------------------*/

#include "fvCFD.H"
#include "dynamicFvMesh.H"
#include "singlePhaseTransportModel.H"
#include "turbulentTransportModel.H"
#include "PhaseIncompressibleTurbulenceModel.H"
#include "demCoupling.H"
#include "divergenceGuard.H"
#include "pimpleControl.H"
#include "CorrectPhi.H"
#include "fvOptions.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

int main(int argc, char *argv[])
{
    argList::addNote
    (
        "Transient solver for incompressible, turbulent flow"
        " of Newtonian fluids with DEM particles (volume-averaged)."
    );

    #include "postProcess.H"

    #include "addCheckCaseOptions.H"
    #include "setRootCaseLists.H"
    #include "createTime.H"
    #include "createDynamicFvMesh.H"
    #include "initContinuityErrs.H"
    #include "createDyMControls.H"
    #include "createFields.H"
    #include "createUfIfPresent.H"
    #include "CourantNo.H"
    #include "setInitialDeltaT.H"

    turbulence->validate();

    // Stops a diverging run with a diagnosis, not a floating-point trap
    divergenceGuard guard(mesh, pimple, U, p, phi, dem);
    dem.onFailure([&guard]() { return std::string(guard.saveLastGood()); });

    // * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

    Info<< "\nStarting time loop\n" << endl;

    while (runTime.run())
    {
        #include "readDyMControls.H"
        #include "CourantNo.H"
        #include "setDeltaT.H"
        guard.read(adjustTimeStep, maxCo);

        ++runTime;

        Info<< "Time = " << runTime.timeName() << nl << endl;

        // --- Particles over the step; then the voidage and exchange fields
        dem.evolve();

        {
            // --- Pressure-velocity PIMPLE corrector loop, the traps off: the
            // guard checks each solve and each outer iteration instead
            divergenceGuard::noTraps noTraps;
            while (pimple.loop())
            {
                if (pimple.firstIter() || moveMeshOuterCorrectors)
                {
                    // Do any mesh changes
                    mesh.controlledUpdate();

                    if (mesh.changing())
                    {
                        MRF.update();

                        if (correctPhi)
                        {
                            // Calculate absolute flux
                            // from the mapped surface velocity
                            phi = mesh.Sf() & Uf();

                            #include "correctPhi.H"

                            // Make the flux relative to the mesh motion
                            fvc::makeRelative(phi, U);
                        }

                        if (checkMeshCourantNo)
                        {
                            #include "meshCourantNo.H"
                        }
                    }
                }

                #include "UEqn.H"

                // --- Pressure corrector loop
                while (pimple.correct())
                {
                    #include "pEqn.H"
                }

                if (pimple.turbCorr())
                {
                    laminarTransport.correct();
                    turbulence->correct();
                }

                guard.check();
            }
        }
        guard.accept();

        runTime.write();

        runTime.printExecutionTime(Info);
    }

    Info<< "End\n" << endl;

    return 0;
}


// ************************************************************************* //
