/*---------------------------------------------------------------------------*\
    Part of Foam::demCoupling (demPimpleFoam project, GPL-3.0-or-later, built
    against OpenFOAM v1912); the class is documented in demCoupling.H.

Description
    demCoupling: the cells a particle reaches and its weights in them
    (coupling { voidageKernel Wendland; }, issue 13 item 3).

    Each particle's volume and exchange are spread over the cells within
    R_i = max(kernelDiameters d_i, kernelCells dx_i) of its centre by the
    Wendland C2 kernel k(r) = 21/(2 pi R^3) (1 - r/R)^4 (1 + 4 r/R) (in 2D
    the same form in the plane, 7/(pi R^2) ...): the weight of cell c is the
    integral of k over c (tetrahedra cell centre - face centre - edge,
    4-point Gauss rule, subdivided until an edge is below R/3), normalised
    so that the weights of a particle sum to 1 (the kernel's part across a
    wall goes back to the fluid cells; the volume check stays exact). The
    same weights average the fluid at the particle (interpolateFluid), so the
    force on a particle is minus what its cells receive.

    Without the kernel only the host cell's size dx_i is found (R_i = dx_i),
    for the undisturbed-velocity correction.

    On a 2D mesh with undisturbedVelocity a particle thicker than the
    mesh's depth h puts h/d of its volume and exchange into the cells (the
    Rust side's coupling::fluid_share): the fluid sees a row of touching
    spheres d apart, as on a mesh of depth d, not overlapping ones h apart,
    whose disturbance (4.3 times the slip at d = 2 h and Re 1) no
    correction settles on (cases/settlingSphere README).

\*---------------------------------------------------------------------------*/

#include "demCouplingTools.H"

#include "DynamicList.H"

using namespace Foam::demCouplingTools;

// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace
{

//- Wendland C2 kernel at distance r, support R, in 3D or in the plane
inline Foam::scalar wendland
(
    const Foam::scalar r,
    const Foam::scalar R,
    const bool planar
)
{
    if (r >= R)
    {
        return 0;
    }
    const Foam::scalar q = r/R;
    const Foam::scalar s = (1 - q)*(1 - q);
    const Foam::scalar shape = s*s*(1 + 4*q);
    return
        planar
      ? 7/(Foam::constant::mathematical::pi*R*R)*shape
      : 21/(Foam::constant::mathematical::twoPi*R*R*R)*shape;
}


//- Distance from x to the box [lo, hi], ignoring component skip (-1: none)
inline Foam::scalar boxDistance
(
    const Foam::point& x,
    const Foam::boundBox& bb,
    const Foam::label skip
)
{
    Foam::scalar d2 = 0;
    for (Foam::direction k = 0; k < Foam::vector::nComponents; ++k)
    {
        if (Foam::label(k) == skip)
        {
            continue;
        }
        const Foam::scalar below = bb.min()[k] - x[k];
        const Foam::scalar above = x[k] - bb.max()[k];
        const Foam::scalar out = Foam::max(Foam::max(below, above), 0.0);
        d2 += out*out;
    }
    return Foam::sqrt(d2);
}


//- Integral of the kernel over the tetrahedron (a, b, c, d), subdivided
//  level times into 8 (edge midpoints)
Foam::scalar tetIntegral
(
    const Foam::point& x,
    const Foam::scalar R,
    const Foam::label skip,
    const Foam::point& a,
    const Foam::point& b,
    const Foam::point& c,
    const Foam::point& d,
    const Foam::label level
)
{
    using namespace Foam;

    // Entirely outside the support: nothing
    boundBox bb(a, a);
    bb.add(b);
    bb.add(c);
    bb.add(d);
    if (boxDistance(x, bb, skip) >= R)
    {
        return 0;
    }

    if (level > 0)
    {
        const point ab(0.5*(a + b)), ac(0.5*(a + c)), ad(0.5*(a + d));
        const point bc(0.5*(b + c)), bd(0.5*(b + d)), cd(0.5*(c + d));
        const label l = level - 1;
        return
            tetIntegral(x, R, skip, a, ab, ac, ad, l)
          + tetIntegral(x, R, skip, ab, b, bc, bd, l)
          + tetIntegral(x, R, skip, ac, bc, c, cd, l)
          + tetIntegral(x, R, skip, ad, bd, cd, d, l)
            // The octahedron left, as four tetrahedra around ac-bd
          + tetIntegral(x, R, skip, ab, ac, ad, bd, l)
          + tetIntegral(x, R, skip, ab, ac, bc, bd, l)
          + tetIntegral(x, R, skip, ac, ad, cd, bd, l)
          + tetIntegral(x, R, skip, ac, bc, cd, bd, l);
    }

    const scalar volume = mag(((b - a) ^ (c - a)) & (d - a))/6;

    // 4-point Gauss rule (degree 2)
    const scalar alpha = 0.5854101966249685;
    const scalar beta = 0.1381966011250105;
    const point q[4] =
    {
        alpha*a + beta*(b + c + d),
        alpha*b + beta*(a + c + d),
        alpha*c + beta*(a + b + d),
        alpha*d + beta*(a + b + c)
    };
    scalar sum = 0;
    for (const point& p : q)
    {
        vector r(p - x);
        if (skip >= 0)
        {
            r[skip] = 0;
        }
        sum += wendland(mag(r), R, skip >= 0);
    }
    return 0.25*volume*sum;
}

} // End anonymous namespace


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

void Foam::demCoupling::setKernelMesh()
{
    if (cellBb_.size() == mesh_.nCells())
    {
        return;
    }

    cellBb_.setSize(mesh_.nCells());
    const pointField& points = mesh_.points();
    const labelListList& cellPoints = mesh_.cellPoints();
    forAll(cellBb_, celli)
    {
        cellBb_[celli] = boundBox(points, cellPoints[celli], false);
    }
    visited_.setSize(mesh_.nCells(), -1);

    emptyDirection_ = -1;
    kernelDepth_ = 0;
    const Vector<label>& directions = mesh_.geometricD();
    for (direction d = 0; d < vector::nComponents; ++d)
    {
        if (directions[d] < 0)
        {
            emptyDirection_ = d;
            kernelDepth_ = mesh_.bounds().span()[d];
        }
    }
}


Foam::scalar Foam::demCoupling::cellSize(const label celli) const
{
    const scalar V = mesh_.V()[celli];
    return emptyDirection_ >= 0 ? sqrt(V/kernelDepth_) : cbrt(V);
}


Foam::scalar Foam::demCoupling::kernelWeight
(
    const label celli,
    const point& x,
    const scalar R
) const
{
    const pointField& points = mesh_.points();
    const point& cc = mesh_.cellCentres()[celli];
    const cell& c = mesh_.cells()[celli];

    // Subdivide until a tetrahedron's edge (about half the cell) is below
    // R/3: at most 3 levels (512 pieces of each)
    const scalar h = 0.5*cellSize(celli);
    label level = 0;
    for (scalar e = h; e > R/3 && level < 3; e *= 0.5)
    {
        ++level;
    }

    scalar w = 0;
    for (const label facei : c)
    {
        const face& f = mesh_.faces()[facei];
        const point& fc = mesh_.faceCentres()[facei];
        forAll(f, k)
        {
            w += tetIntegral
            (
                x, R, emptyDirection_,
                cc, fc, points[f[k]], points[f.nextLabel(k)],
                level
            );
        }
    }
    return w;
}


void Foam::demCoupling::spreadParticles()
{
    setKernelMesh();

    const rust::Slice<const double> x = scene_->positions();
    const rust::Slice<const double> d = scene_->diameters();
    const rust::Slice<const std::int32_t> cells = scene_->cells();
    const label n = cells.size();

    kernelRadius_.setSize(n);
    cellSize_.setSize(n);
    kernelOffsets_.clear();
    kernelCells_.clear();
    kernelWeights_.clear();
    kernelOffsets_.push_back(0);

    const labelListList& cellCells = mesh_.cellCells();
    DynamicList<label> front;
    for (label i = 0; i < n; ++i)
    {
        const label host = cells[i];
        cellSize_[i] = cellSize(host);
        if (!kernel_)
        {
            kernelRadius_[i] = cellSize_[i];
            continue;
        }
        const scalar R =
            max
            (
                kernelDiameters_*d[i],
                kernelCellSizes_*cellSize_[i]
            );
        kernelRadius_[i] = R;
        const point xi(pointAt(x, i));

        // Walk out from the host cell through face neighbours while their
        // bounding boxes come within R (the support is convex)
        const std::size_t start = kernelCells_.size();
        scalar sum = 0;
        front.clear();
        front.append(host);
        visited_[host] = i;
        for (label k = 0; k < front.size(); ++k)
        {
            const label celli = front[k];
            const scalar w = kernelWeight(celli, xi, R);
            if (w > 0)
            {
                kernelCells_.push_back(celli);
                kernelWeights_.push_back(w);
                sum += w;
            }
            for (const label nbr : cellCells[celli])
            {
                if
                (
                    visited_[nbr] != i
                 && boxDistance(xi, cellBb_[nbr], emptyDirection_) < R
                )
                {
                    visited_[nbr] = i;
                    front.append(nbr);
                }
            }
        }
        // Marks are by particle index: clear them for the next step's i
        for (const label celli : front)
        {
            visited_[celli] = -1;
        }

        if (sum > 0)
        {
            for (std::size_t k = start; k < kernelCells_.size(); ++k)
            {
                kernelWeights_[k] /= sum;
            }
        }
        else
        {
            // A support too small to meet a Gauss point: the host cell
            kernelCells_.resize(start);
            kernelWeights_.resize(start);
            kernelCells_.push_back(host);
            kernelWeights_.push_back(1);
        }
        kernelOffsets_.push_back(std::uint32_t(kernelCells_.size()));
    }

    if (n > 0 && !spreadReported_)
    {
        spreadReported_ = true;
        reportSpread();
    }
}


void Foam::demCoupling::reportSpread() const
{
    const rust::Slice<const double> d = scene_->diameters();
    const label n = d.size();

    // The radii, once: what the kernel rule gave (cellSize.py checks them
    // against its own)
    if (kernel_)
    {
        scalar lo = GREAT, hi = 0;
        for (label i = 0; i < n; ++i)
        {
            lo = min(lo, kernelRadius_[i]/d[i]);
            hi = max(hi, kernelRadius_[i]/d[i]);
        }
        Info<< "DEM: kernel radius R/d " << lo << " to " << hi
            << " over " << n << " particles" << endl;
    }

    // A 2D mesh thinner than a particle: with undisturbedVelocity the fluid
    // holds depth/d of it (a row of touching spheres, validated); without,
    // a row of overlapping spheres one depth apart
    label thick = 0;
    scalar largest = 0;
    for (label i = 0; i < n; ++i)
    {
        largest = max(largest, d[i]);
        thick += (emptyDirection_ >= 0 && d[i] > kernelDepth_);
    }
    if (thick > 0 && undisturbed_)
    {
        Info<< "DEM: " << thick << " of " << n << " particles are thicker"
            << " than the 2D mesh's depth " << kernelDepth_ << " m (largest"
            << " d = " << largest << " m): the fluid holds depth/d of each,"
            << " a row of touching spheres d apart" << endl;
    }
    else if (thick > 0)
    {
        WarningInFunction
            << thick << " of " << n << " particles are thicker than the 2D"
            << " mesh's depth " << kernelDepth_ << " m (largest d = "
            << largest << " m): the fluid sees a row of overlapping spheres"
            << " one depth apart, and no lone sphere's drag. Make the mesh"
            << " at least as deep as the largest particle, or set"
            << " undisturbedVelocity EsmailyHorwitz (the fluid then holds"
            << " depth/d of each: cases/settlingSphere README)" << endl;
    }
}


template<class Type>
Type Foam::demCoupling::kernelAverage
(
    const GeometricField<Type, fvPatchField, volMesh>& f,
    const label i
) const
{
    Type sum(Zero);
    for (std::uint32_t k = kernelOffsets_[i]; k < kernelOffsets_[i + 1]; ++k)
    {
        sum += kernelWeights_[k]*f[kernelCells_[k]];
    }
    return sum;
}


template Foam::scalar Foam::demCoupling::kernelAverage
(
    const volScalarField&,
    const label
) const;

template Foam::vector Foam::demCoupling::kernelAverage
(
    const volVectorField&,
    const label
) const;


// ************************************************************************* //
