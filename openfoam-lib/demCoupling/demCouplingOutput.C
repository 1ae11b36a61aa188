/*---------------------------------------------------------------------------*\
    Part of Foam::demCoupling (demPimpleFoam project, GPL-3.0-or-later, built
    against OpenFOAM v1912); the class is documented in demCoupling.H.

Description
    demCoupling: what it writes. The model list and one line a step in the
    log, postProcessing/dem/<startTime>/dem.dat and track.dat, and the
    particles in OpenFOAM's lagrangian format (cloud "dem").

\*---------------------------------------------------------------------------*/

#include "demCouplingTools.H"

#include "passiveParticleCloud.H"

using namespace Foam::demCouplingTools;

// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

void Foam::demCoupling::logModels() const
{
    // The active models, one log line each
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


void Foam::demCoupling::createOutput()
{
    const Time& runTime = mesh_.time();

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
    aggregateId_.reset(new IOField<label>(fieldIO("aggregateId")));
    material_.reset(new IOField<label>(fieldIO("material")));
    writeOpt() = IOobject::AUTO_WRITE;

    if (!Pstream::master())
    {
        return;
    }

    const fileName dir
    (
        runTime.globalPath()/"postProcessing"/"dem"/runTime.timeName()
    );
    mkDir(dir);
    datFile_.reset(new OFstream(dir/"dem.dat"));
    datFile_().precision(12);
    datFile_()
        << "# Time particles substeps kineticEnergy maxOverlapByD"
        << " contacts wallContacts fineParticles" << endl;

    // Where the particles are and went (the bookkeeping), the aggregates
    // and the wall deposits: one column each, named
    particlesFile_.reset(new OFstream(dir/"particles.dat"));
    particlesFile_().precision(12);
    {
        const polyBoundaryMesh& patches = mesh_.boundaryMesh();
        OFstream& os = particlesFile_();
        os  << "# Time injected inSystem";
        for (const label patchi : openPatches_)
        {
            os  << " left_" << patches[patchi].name();
        }
        os  << " lost aggregates aggregateParticles meanAggregateSize"
            << " largestAggregate wallTouching";
        for (const label patchi : wallPatches_)
        {
            const word& name = patches[patchi].name();
            os  << ' ' << name << "_touching " << name << "_upper "
                << name << "_lower";
        }
        os  << endl;
    }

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


void Foam::demCoupling::report
(
    const dem::StepReport& r,
    const scalar Dt,
    const scalar t
)
{
    // Fields 3 and 5 (particles, substeps) are read by scripts (ergunBed):
    // what is new goes at the end
    Info<< "DEM: particles " << label(scene_->size())
        << " substeps " << label(r.substeps)
        << " KE " << r.kinetic_energy
        << " maxOverlap/d " << r.max_overlap_by_diameter;
    if (injecting_)
    {
        Info<< " injected " << label(dem::injected(*scene_));
    }
    if (label(r.fine_particles) < label(r.particles))
    {
        Info<< " fine " << label(r.fine_particles);
    }
    if (couplingInterval_ > 1)
    {
        Info<< " (evolved by " << Dt << " s to t = " << t << ")";
    }
    Info<< endl;

    writeTrack(t);
    writeParticles(t);

    if (datFile_.valid())
    {
        datFile_()
            << t << tab << label(r.particles) << tab << label(r.substeps)
            << tab << r.kinetic_energy << tab << r.max_overlap_by_diameter
            << tab << label(r.contacts) << tab << label(r.wall_contacts)
            << tab << label(r.fine_particles) << endl;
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

    OFstream& os = trackFile_();
    for (const label id : trackIds_)
    {
        const std::int64_t i = dem::index_of(*scene_, std::uint64_t(id));
        if (i < 0)
        {
            continue;   // left the mesh
        }
        os  << t << ' ' << id
            << ' ' << x[3*i] << ' ' << x[3*i + 1] << ' ' << x[3*i + 2]
            << ' ' << v[3*i] << ' ' << v[3*i + 1] << ' ' << v[3*i + 2]
            << ' ' << w[3*i] << ' ' << w[3*i + 1] << ' ' << w[3*i + 2]
            << nl;
    }
    os.flush();
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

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
    const rust::Slice<const std::int32_t> cells = scene_->cells();
    const rust::Slice<const std::uint16_t> materials = scene_->materials();
    const label n = cells.size();
    dem::AggregateReport agg;
    {
        fpeGuard guard;
        agg = dem::aggregates(*scene_);
    }

    cloud_->clear();
    IOField<scalar>& dField = d_();
    IOField<vector>& UField = Up_();
    IOField<vector>& omegaField = omega_();
    IOField<label>& aggregateField = aggregateId_();
    IOField<label>& materialField = material_();
    dField.setSize(n);
    UField.setSize(n);
    omegaField.setSize(n);
    aggregateField.setSize(n);
    materialField.setSize(n);

    for (label i = 0; i < n; ++i)
    {
        passiveParticle* pPtr =
            new passiveParticle(mesh_, pointAt(x, i), cells[i]);
        pPtr->origId() = label(ids[i]);
        cloud_->addParticle(pPtr);

        dField[i] = d[i];
        UField[i] = pointAt(v, i);
        omegaField[i] = pointAt(w, i);
        // -1: alone; else the smallest global id of its aggregate
        aggregateField[i] = label(agg.label[i]);
        // The index in demProperties' materials (in the order given)
        materialField[i] = label(materials[i]);
    }

    writeState();

    return cloud_->writeObject(fmt, ver, cmp, valid);
}


// ************************************************************************* //
