/* hexa_links.h -- what the scalar rod-distance loop (hexa_batch.c) and its lane form (hexa_simd_block.h)
 * share: the rod pairs whose platform joints coincide at theta_P = 120 deg, 0-based (1,2), (3,4), (0,5)
 * (left out of the paper constraint mode's rod clearance). */
#ifndef HEXA_LINKS_H
#define HEXA_LINKS_H

#define HEXA_COINCIDENT_INIT { \
    {0, 0, 0, 0, 0, 1}, {0, 0, 1, 0, 0, 0}, {0, 1, 0, 0, 0, 0}, \
    {0, 0, 0, 0, 1, 0}, {0, 0, 0, 1, 0, 0}, {1, 0, 0, 0, 0, 0}}

#endif
