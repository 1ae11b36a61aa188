Info<< "Reading field p\n" << endl;
volScalarField p
(
    IOobject
    (
        "p",
        runTime.timeName(),
        mesh,
        IOobject::MUST_READ,
        IOobject::AUTO_WRITE
    ),
    mesh
);

Info<< "Reading field U\n" << endl;
volVectorField U
(
    IOobject
    (
        "U",
        runTime.timeName(),
        mesh,
        IOobject::MUST_READ,
        IOobject::AUTO_WRITE
    ),
    mesh
);

#include "createPhi.H"


label pRefCell = 0;
scalar pRefValue = 0.0;
setRefCell(p, pimple.dict(), pRefCell, pRefValue);
mesh.setFluxRequired(p.name());


singlePhaseTransportModel laminarTransport(U, phi);

// The particles (constant/demProperties): voidage, exchange fields and the
// lagrangian output
demCoupling dem(U, p);
const volScalarField& voidage = dem.voidage();

// phi is the flux of U (as in DPMFoam); voidagePhi, that of voidage*U
surfaceScalarField voidagePhi("voidagePhi", fvc::interpolate(voidage)*phi);

// The phase form weights the stress with the voidage: div(eps nuEff grad U)
autoPtr<PhaseIncompressibleTurbulenceModel<singlePhaseTransportModel>>
turbulence
(
    PhaseIncompressibleTurbulenceModel<singlePhaseTransportModel>::New
    (
        voidage,
        U,
        voidagePhi,
        phi,
        laminarTransport
    )
);

#include "createMRF.H"
#include "createFvOptions.H"
