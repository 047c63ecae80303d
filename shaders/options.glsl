// Compile-time options of the ray caster. The C++ builder (widget/gl/renderer.cpp) writes the
// #defines from typed options; every macro has a default and a range guard here.
#ifndef POLYISO_OPTIONS_GLSL
#define POLYISO_OPTIONS_GLSL

// Rendering mode: 0 = Exact (cell DDA + Bernstein roots), 1 = PaperMarch (the paper's method).
#ifndef POLYISO_MODE
#define POLYISO_MODE 0
#endif
#if POLYISO_MODE != 0 && POLYISO_MODE != 1
#error POLYISO_MODE must be 0 (Exact) or 1 (PaperMarch)
#endif

// Maximum number of transparent isosurfaces and slices (array sizes; C++ kMax* must match).
#ifndef POLYISO_MAX_TRANSPARENT
#define POLYISO_MAX_TRANSPARENT 6
#endif
#if POLYISO_MAX_TRANSPARENT < 1 || POLYISO_MAX_TRANSPARENT > 16
#error POLYISO_MAX_TRANSPARENT must be in [1, 16]
#endif
#ifndef POLYISO_MAX_SLICES
#define POLYISO_MAX_SLICES 4
#endif
#if POLYISO_MAX_SLICES < 1 || POLYISO_MAX_SLICES > 8
#error POLYISO_MAX_SLICES must be in [1, 8]
#endif
// Levels of the bounds pyramid the shader can address (a 4096^3 grid with 4-cell bricks has 11).
#ifndef POLYISO_MAX_PYRAMID_LEVELS
#define POLYISO_MAX_PYRAMID_LEVELS 16
#endif

// Root isolation (Exact mode): subdivision depth limit. A float interval of 2^-20 of one cell
// segment is below float resolution of tau; a hull that still straddles zero there is reported
// as a (tangent) contact, like the CPU reference does at its depth limit.
#ifndef POLYISO_ROOT_MAX_DEPTH
#define POLYISO_ROOT_MAX_DEPTH 20
#endif
#if POLYISO_ROOT_MAX_DEPTH < 4 || POLYISO_ROOT_MAX_DEPTH > 24
#error POLYISO_ROOT_MAX_DEPTH must be in [4, 24]
#endif
// Subdivision nodes visited per root search at most (a degree-6 polynomial needs few; the cap
// only bounds the loop). When reached, the current node's start is reported as the root.
#ifndef POLYISO_ROOT_MAX_NODES
#define POLYISO_ROOT_MAX_NODES 256
#endif
// Safeguarded Newton steps when polishing an isolated simple root.
#ifndef POLYISO_ROOT_POLISH_STEPS
#define POLYISO_ROOT_POLISH_STEPS 12
#endif
// Polishing stops when the bracket is this narrow (in units of the isolating interval).
#ifndef POLYISO_ROOT_POLISH_TOL
#define POLYISO_ROOT_POLISH_TOL 1.0e-6
#endif
// Exact mode: the float ray's distance from Camera::rayForPixel's double ray is taken to be at
// most this many 2^-24 (|o| + t |d|) cells per axis (grid space, max norms): a bound with margin for
// the rounding of the ray uniforms, of the direction's sum and normalize and of o + t d (measured:
// 0.7 on kitten.xyz at N = 64). A cell whose root search fails closer to an isovalue than that error
// can move g is searched again on the double ray (traverse.glsl, preciseCellSegment).
#ifndef POLYISO_RAY_ERROR_ULPS
#define POLYISO_RAY_ERROR_ULPS 16.0
#endif
// After a transparent surface is hit, its next hit is searched from this far (in cells) beyond
// the previous one, so that one crossing is not composited twice.
#ifndef POLYISO_REHIT_GAP_CELLS
#define POLYISO_REHIT_GAP_CELLS 1.0e-3
#endif

// Skipping (Exact mode). POLYISO_USE_PYRAMID 1 = skip bricks by the min/max pyramid.
// POLYISO_USE_CELL_BOUNDS: 1 = skip a cell by its Bernstein range read from a per-cell RG32F
// texture (one fetch; the range is computed on upload from the float coefficients the shader
// uses and rounded outward), 2 = compute the range in the shader from the 27 coefficients,
// 0 = no cell test (the segment polynomial's own hull still rejects). All are exact: they never
// drop a crossing; the alternatives exist for measurements.
#ifndef POLYISO_USE_PYRAMID
#define POLYISO_USE_PYRAMID 1
#endif
#ifndef POLYISO_USE_CELL_BOUNDS
#define POLYISO_USE_CELL_BOUNDS 1
#endif
#if POLYISO_USE_CELL_BOUNDS < 0 || POLYISO_USE_CELL_BOUNDS > 2
#error POLYISO_USE_CELL_BOUNDS must be 0, 1 or 2
#endif

// POLYISO_SPARSE 1: coefficients come from a brick atlas through a per-brick slot texture
// (bspline.glsl); uCellRange is then a per-slot RG16F texture of the cells of stored bricks
// (POLYISO_USE_CELL_BOUNDS 1, the renderer's choice) and POLYISO_POINT_EVAL_TRILINEAR must be 0
// (trilinear fetches would cross slot borders).
#ifndef POLYISO_SPARSE
#define POLYISO_SPARSE 0
#endif
#if POLYISO_SPARSE != 0 && POLYISO_SPARSE != 1
#error POLYISO_SPARSE must be 0 or 1
#endif

// POLYISO_COEFF_BUFFER 1: a dense grid's coefficients come from the buffer texture uCoeffBuf
// ((N+2)^3 R32F texels, x fastest) instead of the 3D texture uCoeffTex (Renderer chooses it
// where the grid fits GL_MAX_TEXTURE_BUFFER_SIZE).
#ifndef POLYISO_COEFF_BUFFER
#define POLYISO_COEFF_BUFFER 0
#endif
#if POLYISO_COEFF_BUFFER && (POLYISO_SPARSE || POLYISO_POINT_EVAL_TRILINEAR)
#error POLYISO_COEFF_BUFFER is for dense grids with POLYISO_POINT_EVAL_TRILINEAR 0
#endif

// Point evaluation of g (slices): 0 = 27 texelFetch of the coefficients, 1 = 8 trilinear
// fetches (Sigg–Hadwiger). See renderer.cpp for the measurement behind the default.
#ifndef POLYISO_POINT_EVAL_TRILINEAR
#define POLYISO_POINT_EVAL_TRILINEAR 0
#endif
#if POLYISO_SPARSE && POLYISO_POINT_EVAL_TRILINEAR
#error POLYISO_SPARSE needs POLYISO_POINT_EVAL_TRILINEAR 0
#endif

// PaperMarch: bisection steps after a sign change (the paper uses 5).
#ifndef POLYISO_PAPER_BISECTIONS
#define POLYISO_PAPER_BISECTIONS 5
#endif
// Largest Mmax the PaperMarch loop accepts (uMaxSteps is clamped to it).
#ifndef POLYISO_PAPER_MAX_STEPS_LIMIT
#define POLYISO_PAPER_MAX_STEPS_LIMIT 100000
#endif

// Front-to-back compositing stops when accumulated opacity reaches this (early termination):
// the remaining contribution is below half an 8-bit step.
#ifndef POLYISO_OPACITY_SATURATION
#define POLYISO_OPACITY_SATURATION 0.998
#endif

// POLYISO_DEBUG_COUNTERS 1 (Exact mode): count the work of each pixel and write it to a third
// colour output, vec4(cells visited, ray polynomials built, root iterations, pyramid tests):
// cells visited = cells of non-skipped bricks that the DDA enters; polynomials = degree-6
// Bernstein polynomials built (cells whose range passes; a cell rebuilt on the double ray counts
// twice); root iterations = subdivision nodes plus Newton steps; pyramid tests = brick range
// lookups (pyramid and sparse sub-bricks). A separate program variant: the normal path compiles
// none of it.
#ifndef POLYISO_DEBUG_COUNTERS
#define POLYISO_DEBUG_COUNTERS 0
#endif
#if POLYISO_DEBUG_COUNTERS != 0 && POLYISO_DEBUG_COUNTERS != 1
#error POLYISO_DEBUG_COUNTERS must be 0 or 1
#endif
#if POLYISO_DEBUG_COUNTERS
vec4 gCounters = vec4(0.0);
#define POLYISO_COUNT(i, n) gCounters[i] += float(n)
#else
#define POLYISO_COUNT(i, n)
#endif
#define POLYISO_COUNTER_CELLS 0
#define POLYISO_COUNTER_POLYS 1
#define POLYISO_COUNTER_ROOT_ITERS 2
#define POLYISO_COUNTER_PYRAMID 3

// Not an option: a finite float larger than any ray parameter or field value we handle; stands
// for "never" / "unbounded" (GLSL has no portable infinity literal).
#define POLYISO_FLT_BIG 3.0e38

#endif // POLYISO_OPTIONS_GLSL
