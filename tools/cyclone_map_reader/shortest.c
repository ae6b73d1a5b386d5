#include "shortest.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The shortest decimal that reads back as x (> 0, finite): its digits (no point, no trailing
   zeros) and the decimal exponent of the first. printf rounds correctly, so for each length
   the closest decimal of that length is tried first; next to a power of two the rounding
   interval is lopsided and a neighbour of it may read back when it does not, so those too. */
static void shortest(double x, char digits[20], int* count, int* exponent) {
  char buf[40];
  for (int n = 1; n <= 17; ++n) {
    snprintf(buf, sizeof buf, "%.*e", n - 1, x);
    /* buf: d[.ddd]e[+-]XX */
    char mantissa[20];
    int m = 0;
    const char* p = buf;
    for (; *p != 'e'; ++p) {
      if (*p != '.') mantissa[m++] = *p;
    }
    int e = atoi(p + 1);
    int found = strtod(buf, NULL) == x;
    for (int step = -1; !found && step <= 1 && n < 17; step += 2) {
      /* mantissa +- one unit in the last place, carrying (no zero or 10^n results: those
         have fewer digits and were tried already). */
      char c[20];
      memcpy(c, mantissa, (size_t)m);
      int i = m - 1;
      while (i >= 0) {
        if (step > 0 && c[i] == '9') {
          c[i--] = '0';
        } else if (step < 0 && c[i] == '0') {
          c[i--] = '9';
        } else {
          c[i] = (char)(c[i] + step);
          break;
        }
      }
      if (i < 0 || c[0] == '0') continue;
      char text[48];
      snprintf(text, sizeof text, "%c.%.*se%d", c[0], m - 1, c + 1, e);
      if (strtod(text, NULL) == x) {
        memcpy(mantissa, c, (size_t)m);
        found = 1;
      }
    }
    if (found || n == 17) {
      while (m > 1 && mantissa[m - 1] == '0') --m;
      memcpy(digits, mantissa, (size_t)m);
      *count = m;
      *exponent = e;
      return;
    }
  }
}

char* flockmap_format_double(double x, char out[FLOCKMAP_NUMBER_CHARS]) {
  char* o = out;
  if (isnan(x)) {
    strcpy(out, "nan");
    return out;
  }
  if (signbit(x)) {
    *o++ = '-';
    x = -x;
  }
  if (isinf(x)) {
    strcpy(o, "inf");
    return out;
  }
  if (x == 0) {
    strcpy(o, "0");
    return out;
  }
  char d[20];
  int n = 0, e = 0;
  shortest(x, d, &n, &e);
  if (e < -4 || e >= 16) {
    *o++ = d[0];
    if (n > 1) {
      *o++ = '.';
      memcpy(o, d + 1, (size_t)(n - 1));
      o += n - 1;
    }
    *o++ = 'e';
    *o++ = e < 0 ? '-' : '+';
    int a = abs(e);
    if (a >= 100) *o++ = (char)('0' + a / 100);
    *o++ = (char)('0' + a / 10 % 10);
    *o++ = (char)('0' + a % 10);
  } else if (e >= 0) {
    for (int i = 0; i <= e || i < n; ++i) {
      if (i == e + 1) *o++ = '.';
      *o++ = i < n ? d[i] : '0';
    }
  } else {
    *o++ = '0';
    *o++ = '.';
    for (int i = 0; i < -e - 1; ++i) *o++ = '0';
    memcpy(o, d, (size_t)n);
    o += n;
  }
  *o = '\0';
  return out;
}
