/*
 * Numbers as the CSV of a result writes them (hydrofmu/master/results.py): each double as the
 * shortest decimal text that reads back as the same double, laid out as Python's repr lays it
 * out (positional for decimal exponents -4 .. 15, else d.ddde+XX), a whole number without its
 * ".0". The Python writer (results.shortest) is the reference; a test holds the two to the
 * byte over every shipped scenario and over millions of drawn doubles.
 *
 * The digits are found by the Ryu algorithm (Ulf Adams, "Ryu: fast float-to-string
 * conversion", PLDI 2018), written afresh here: the double's rounding interval [mm, mp] around
 * its value v is scaled by a power of ten held to 125 bits, exactly enough that the scaled
 * interval's integer parts are exact; digits are then removed while the interval still holds
 * one number with fewer digits, and the last kept digit is rounded to the nearest (ties to even,
 * as Python's correctly rounded repr). The powers of five it needs are computed by Python with
 * exact integers (library.py: shortest_tables) and handed over once with hf_shortest_tables.
 */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#define MANTISSA_BITS 52
#define EXPONENT_BIAS 1023
#define POW5_BITS 125        /* bits of each power of five, and of each inverse */
#define POW5_COUNT 326       /* 5^0 .. 5^325: the exponents of the smallest doubles */
#define POW5_INV_COUNT 342   /* 5^-0 .. 5^-341: those of the largest */

static uint64_t pow5[POW5_COUNT][2];         /* 5^i >> (bits(5^i) - 125), low word first */
static uint64_t pow5_inverse[POW5_INV_COUNT][2];   /* 2^(bits(5^q) - 1 + 125) / 5^q + 1 */
static int tables_set = 0;

/* The tables, from Python (each entry low 64 bits, then high); 0 if the counts are not this
 * file's. Called once, when the library is loaded. */
int hf_shortest_tables(const uint64_t *powers, size_t n_powers, const uint64_t *inverses,
                       size_t n_inverses) {
    if (n_powers != POW5_COUNT || n_inverses != POW5_INV_COUNT) return 0;
    memcpy(pow5, powers, sizeof pow5);
    memcpy(pow5_inverse, inverses, sizeof pow5_inverse);
    tables_set = 1;
    return 1;
}

/* The tables' sizes, for Python to compute them. */
void hf_shortest_counts(size_t *n_powers, size_t *n_inverses, unsigned *bits) {
    *n_powers = POW5_COUNT;
    *n_inverses = POW5_INV_COUNT;
    *bits = POW5_BITS;
}

/* the length in bits of 5^e, floor(e log2 5) + 1, for 0 <= e <= 3528 (1217359 / 2^19 is
 * log2 5 to 7 digits) */
static int pow5_bits(int e) { return (int)(((uint32_t)e * 1217359u) >> 19) + 1; }
/* floor(log10(2^e)) for 0 <= e <= 1650 */
static int log10_pow2(int e) { return (int)(((uint32_t)e * 78913u) >> 18); }
/* floor(log10(5^e)) for 0 <= e <= 2620 */
static int log10_pow5(int e) { return (int)(((uint32_t)e * 732923u) >> 20); }

static int multiple_of_pow5(uint64_t value, int p) {
    int count = 0;
    while (value % 5 == 0) {
        value /= 5;
        count++;
    }
    return count >= p;
}

static int multiple_of_pow2(uint64_t value, int p) {
    return (value & ((UINT64_C(1) << p) - 1)) == 0;
}

/* (m * factor) >> shift for a 128-bit factor and 64 < shift < 128 (the products fit: m has
 * at most 55 bits) */
#if defined(__SIZEOF_INT128__) && !defined(HF_NO_INT128)
static uint64_t multiply_shift(uint64_t m, const uint64_t factor[2], int shift) {
    typedef unsigned __int128 u128;
    u128 low = (u128)m * factor[0];
    u128 high = (u128)m * factor[1];
    return (uint64_t)(((low >> 64) + high) >> (shift - 64));
}
#else  /* compilers without 128-bit integers (MSVC): the same product in 32-bit halves */
static uint64_t high_product(uint64_t a, uint64_t b, uint64_t *low) {
    uint64_t a0 = (uint32_t)a, a1 = a >> 32, b0 = (uint32_t)b, b1 = b >> 32;
    uint64_t p00 = a0 * b0, p01 = a0 * b1, p10 = a1 * b0, p11 = a1 * b1;
    uint64_t middle = (p00 >> 32) + (uint32_t)p01 + (uint32_t)p10;
    *low = (middle << 32) | (uint32_t)p00;
    return p11 + (p01 >> 32) + (p10 >> 32) + (middle >> 32);
}

static uint64_t multiply_shift(uint64_t m, const uint64_t factor[2], int shift) {
    uint64_t low_low, high_low, high_high, sum_low, sum_high;
    uint64_t low_high = high_product(m, factor[0], &low_low);
    high_high = high_product(m, factor[1], &high_low);
    (void)low_low;
    sum_low = low_high + high_low;   /* (low >> 64) + high, as two words */
    sum_high = high_high + (sum_low < low_high);
    shift -= 64;
    return (sum_high << (64 - shift)) | (sum_low >> shift);
}
#endif

/* While the interval [vm, vp] still holds a number with `width` fewer digits (unit = 10^width),
 * drops them from the scaled value vr and both bounds; *round_up: the digits dropped last were
 * half a unit or more. (Inlined with constant units, the divisions are multiplications.) */
static void drop_digits(uint64_t *vr, uint64_t *vp, uint64_t *vm, uint64_t unit, int width,
                        int *removed, int *round_up) {
    while (*vp / unit > *vm / unit) {
        *round_up = *vr % unit >= unit / 2;
        *vr /= unit;
        *vp /= unit;
        *vm /= unit;
        *removed += width;
    }
}

/* Drops the last digit of vr and the bounds, keeping it in *last_removed; *vr_trailing_zeros
 * stays set while every digit dropped before it was a zero. */
static void drop_exact_digit(uint64_t *vr, uint64_t *vp, uint64_t *vm, int *vr_trailing_zeros,
                             int *last_removed, int *removed) {
    *vr_trailing_zeros &= *last_removed == 0;
    *last_removed = (int)(*vr % 10);
    *vr /= 10;
    *vp /= 10;
    *vm /= 10;
    (*removed)++;
}

/* The shortest digits of a positive finite double given by its mantissa and exponent fields:
 * *digits x 10^*exponent. */
static void shortest_digits(uint64_t mantissa_field, int exponent_field, uint64_t *digits,
                            int *exponent) {
    int e2, e10, removed = 0, accept_bounds;
    uint64_t m2, mv, vr, vp, vm, output;
    uint32_t mm_shift;
    int vm_trailing_zeros = 0, vr_trailing_zeros = 0;
    int last_removed = 0;
    if (exponent_field == 0) {
        e2 = 1 - EXPONENT_BIAS - MANTISSA_BITS - 2;
        m2 = mantissa_field;
    } else {
        e2 = exponent_field - EXPONENT_BIAS - MANTISSA_BITS - 2;
        m2 = (UINT64_C(1) << MANTISSA_BITS) | mantissa_field;
    }
    accept_bounds = (m2 & 1) == 0;   /* an even mantissa: strtod rounds the bounds to it */
    /* the interval in units of a quarter of the last place: v = 4 m2, the bounds at
     * +2 and -2 (-1 below a power of two, where the gap below is half the gap above) */
    mv = 4 * m2;
    mm_shift = mantissa_field != 0 || exponent_field <= 1;
    if (e2 >= 0) {
        int q = log10_pow2(e2) - (e2 > 3);
        int shift = -e2 + q + POW5_BITS + pow5_bits(q) - 1;
        e10 = q;
        vr = multiply_shift(4 * m2, pow5_inverse[q], shift);
        vp = multiply_shift(4 * m2 + 2, pow5_inverse[q], shift);
        vm = multiply_shift(4 * m2 - 1 - mm_shift, pow5_inverse[q], shift);
        if (q <= 21) {   /* 5^q may divide the bounds: then the scaled ones are exact */
            if (mv % 5 == 0)
                vr_trailing_zeros = multiple_of_pow5(mv, q);
            else if (accept_bounds)
                vm_trailing_zeros = multiple_of_pow5(mv - 1 - mm_shift, q);
            else
                vp -= multiple_of_pow5(mv + 2, q);
        }
    } else {
        int q = log10_pow5(-e2) - (-e2 > 1);
        int i = -e2 - q;
        int shift = q - (pow5_bits(i) - POW5_BITS);
        e10 = q + e2;
        vr = multiply_shift(4 * m2, pow5[i], shift);
        vp = multiply_shift(4 * m2 + 2, pow5[i], shift);
        vm = multiply_shift(4 * m2 - 1 - mm_shift, pow5[i], shift);
        if (q <= 1) {   /* the bounds are whole: mv has at least q trailing binary zeros */
            vr_trailing_zeros = 1;
            if (accept_bounds)
                vm_trailing_zeros = mm_shift == 1;
            else
                vp--;
        } else if (q < 63) {
            vr_trailing_zeros = multiple_of_pow2(mv, q);
        }
    }
    if (vm_trailing_zeros || vr_trailing_zeros) {
        /* the general case: the lower bound may be in the interval, and a removed tail may be
         * exactly one half */
        while (vp / 10 > vm / 10) {
            vm_trailing_zeros &= vm % 10 == 0;
            drop_exact_digit(&vr, &vp, &vm, &vr_trailing_zeros, &last_removed, &removed);
        }
        if (vm_trailing_zeros)   /* the lower bound is in: drop its zeros too */
            while (vm % 10 == 0)
                drop_exact_digit(&vr, &vp, &vm, &vr_trailing_zeros, &last_removed, &removed);
        if (vr_trailing_zeros && last_removed == 5 && vr % 2 == 0) last_removed = 4;  /* tie */
        output = vr + ((vr == vm && (!accept_bounds || !vm_trailing_zeros)) || last_removed >= 5);
    } else {   /* the common case: no exact tail; four digits at a time first, then two */
        int round_up = 0;
        drop_digits(&vr, &vp, &vm, 10000, 4, &removed, &round_up);
        drop_digits(&vr, &vp, &vm, 100, 2, &removed, &round_up);
        drop_digits(&vr, &vp, &vm, 10, 1, &removed, &round_up);
        output = vr + (vr == vm || round_up);
    }
    while (output % 10 == 0) {   /* a round up to a power of ten */
        output /= 10;
        removed++;
    }
    *digits = output;
    *exponent = e10 + removed;
}

static int decimal_length(uint64_t v) {   /* of at most 17 digits */
    static const uint64_t powers[18] = {
        UINT64_C(1), UINT64_C(10), UINT64_C(100), UINT64_C(1000), UINT64_C(10000),
        UINT64_C(100000), UINT64_C(1000000), UINT64_C(10000000), UINT64_C(100000000),
        UINT64_C(1000000000), UINT64_C(10000000000), UINT64_C(100000000000),
        UINT64_C(1000000000000), UINT64_C(10000000000000), UINT64_C(100000000000000),
        UINT64_C(1000000000000000), UINT64_C(10000000000000000),
        UINT64_C(100000000000000000)};
    int bits, n;   /* the highest set bit of v (v > 0) */
#if defined(__GNUC__)
    bits = 63 - __builtin_clzll(v);
#else
    uint64_t w = v;
    for (bits = 0; w >>= 1; bits++) continue;
#endif
    n = ((bits + 1) * 1233 >> 12) + 1;   /* 2^bits <= v < 2^(bits+1): n or n - 1 digits */
    return n - (v < powers[n - 1]);
}

/* The length decimal digits of v at text, two at a time from the end (eight per 32-bit
 * part, so that the divisions of the two parts do not wait on each other). */
static void write_digits(uint64_t v, int length, char *text) {
    static const char pairs[201] =
        "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
        "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
        "8081828384858687888990919293949596979899";
    char *end = text + length;
    while (end - text > 8) {
        uint32_t low = (uint32_t)(v % 100000000u);
        int k;
        v /= 100000000u;
        for (k = 0; k < 4; k++) {
            end -= 2;
            memcpy(end, pairs + 2 * (low % 100), 2);
            low /= 100;
        }
    }
    {
        uint32_t rest = (uint32_t)v;
        while (end - text >= 2) {
            end -= 2;
            memcpy(end, pairs + 2 * (rest % 100), 2);
            rest /= 100;
        }
        if (end > text) *--end = (char)('0' + rest);
    }
}

/* Writes value as results.shortest writes it at out (room for 24 characters); returns the
 * characters written. */
static size_t write_shortest(double value, char *out) {
    uint64_t bits, digits;
    int exponent_field, exponent, length, point, i;
    char text[20];
    char *p = out;
    memcpy(&bits, &value, sizeof bits);
    exponent_field = (int)((bits >> MANTISSA_BITS) & 0x7ff);
    if (exponent_field == 0x7ff) {
        if (bits & ((UINT64_C(1) << MANTISSA_BITS) - 1)) {
            memcpy(out, "nan", 3);
            return 3;
        }
        if (bits >> 63) *p++ = '-';
        memcpy(p, "inf", 3);
        return (size_t)(p - out) + 3;
    }
    if (bits >> 63) *p++ = '-';
    if ((bits << 1) == 0) {   /* zero of either sign */
        *p++ = '0';
        return (size_t)(p - out);
    }
    shortest_digits(bits & ((UINT64_C(1) << MANTISSA_BITS) - 1), exponent_field, &digits,
                    &exponent);
    length = decimal_length(digits);
    write_digits(digits, length, text);
    point = exponent + length;   /* the digits are 0.ddd x 10^point */
    if (point - 1 < -4 || point - 1 >= 16) {   /* as repr: d.ddde+XX */
        int e = point - 1;
        *p++ = text[0];
        if (length > 1) {
            *p++ = '.';
            memcpy(p, text + 1, (size_t)(length - 1));
            p += length - 1;
        }
        *p++ = 'e';
        *p++ = e < 0 ? '-' : '+';
        if (e < 0) e = -e;
        if (e >= 100) *p++ = (char)('0' + e / 100);
        *p++ = (char)('0' + e / 10 % 10);
        *p++ = (char)('0' + e % 10);
    } else if (point <= 0) {   /* 0.000ddd */
        *p++ = '0';
        *p++ = '.';
        for (i = 0; i < -point; i++) *p++ = '0';
        memcpy(p, text, (size_t)length);
        p += length;
    } else if (point >= length) {   /* a whole number, its zeros written out */
        memcpy(p, text, (size_t)length);
        p += length;
        for (i = length; i < point; i++) *p++ = '0';
    } else {   /* ddd.ddd */
        memcpy(p, text, (size_t)point);
        p += point;
        *p++ = '.';
        memcpy(p, text + point, (size_t)(length - point));
        p += length - point;
    }
    return (size_t)(p - out);
}

/* The rows of a C-ordered rows x columns array as CSV lines (values separated by commas, each
 * line ended by a newline) at out, which holds at least rows x columns x HF_SHORTEST_MAX bytes;
 * returns the bytes written, or 0 if the tables were never set. */
#define HF_SHORTEST_MAX 25   /* "-2.2250738585072014e-308" and its comma */
size_t hf_shortest_rows(const double *data, size_t rows, size_t columns, char *out) {
    char *p = out;
    size_t r, c;
    if (!tables_set) return 0;
    for (r = 0; r < rows; r++) {
        for (c = 0; c < columns; c++) {
            p += write_shortest(data[r * columns + c], p);
            *p++ = c + 1 < columns ? ',' : '\n';
        }
    }
    return (size_t)(p - out);
}

size_t hf_shortest_max(void) { return HF_SHORTEST_MAX; }
