/* Doubles as text, the way flockmap's results files hold them. */
#ifndef FLOCKMAP_SHORTEST_H
#define FLOCKMAP_SHORTEST_H

#ifdef __cplusplus
extern "C" {
#endif

/* Enough for any double: sign, 17 digits, point, "e-308", NUL. */
#define FLOCKMAP_NUMBER_CHARS 32

/* Writes x into out as the monitor writes map.csv (monitor/src/results.cpp: fmt's "{}", and
   "nan" for every NaN): the fewest significant digits that read back as exactly x, in fixed
   notation when the decimal exponent is -4 .. 15 ("0.0001", "1234.5", "100000"), else as
   d.ddde+XX ("1e-05", "1.5e+16"); no trailing ".0" ("1", "-0"). Returns out. */
char* flockmap_format_double(double x, char out[FLOCKMAP_NUMBER_CHARS]);

#ifdef __cplusplus
}
#endif

#endif
