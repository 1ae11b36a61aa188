/*---------------------------------------------------------------------------*\
    continuityErrs.H of demPimpleFoam: OpenFOAM's incompressible
    continuityErrs.H with the voidage, i.e. the error of
    ddt(eps) + div(eps phi) = 0 (exactly div(phi) without particles)
\*---------------------------------------------------------------------------*/

{
    volScalarField contErr(dem.ddtVoidage() + fvc::div(voidagePhi));

    scalar sumLocalContErr = runTime.deltaTValue()*
        mag(contErr)().weightedAverage(mesh.V()).value();

    scalar globalContErr = runTime.deltaTValue()*
        contErr.weightedAverage(mesh.V()).value();
    cumulativeContErr += globalContErr;

    Info<< "time step continuity errors : sum local = " << sumLocalContErr
        << ", global = " << globalContErr
        << ", cumulative = " << cumulativeContErr
        << endl;
}

// ************************************************************************* //
