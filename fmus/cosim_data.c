/* The data block of a component (a log's samples): read at instantiation from the FMU's
 * resources folder into p after the visible parameters (cosim_component.h describes the
 * file). Every problem (no or an unreadable resource location, a missing, truncated,
 * foreign or corrupted file) is an error with a logged message naming the file. */
#include "cosim_instance.h" /* first: it sets up the C library (MinGW) */

#include <stdio.h>
#include <string.h>

static int hex_digit(char ch) {
    if (ch >= '0' && ch <= '9') return ch - '0';
    if (ch >= 'a' && ch <= 'f') return ch - 'a' + 10;
    if (ch >= 'A' && ch <= 'F') return ch - 'A' + 10;
    return -1;
}

static int letter(char ch) { return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z'); }

/* The local path of a file URI (file:///p, file:/p, file://localhost/p; %XX decoded;
 * file:///C:/p is C:/p), allocated; NULL after logging why. */
static char *uri_path(Instance *c, const char *fn, const char *uri) {
    const char *s = uri + 5;
    char *out, *o;
    if (strncmp(uri, "file:", 5) != 0)
        return cosim_fail(c, "%s: resource location %s is not a file URI", fn, uri), NULL;
    if (s[0] == '/' && s[1] == '/') { /* an authority: empty or localhost only */
        s += 2;
        if (strncmp(s, "localhost", 9) == 0) s += 9;
    }
    if (*s != '/')
        return cosim_fail(c, "%s: resource location %s is not a local absolute path", fn,
                          uri), NULL;
    if (letter(s[1]) && s[2] == ':') s++; /* a Windows drive */
    out = (char *)cosim_allocate(c, strlen(s) + 1, 1);
    if (!out) return cosim_fail(c, "%s: out of memory", fn), NULL;
    for (o = out; *s; s++) {
        if (*s == '%') {
            int hi = hex_digit(s[1]), lo = hi < 0 ? -1 : hex_digit(s[2]);
            if (hi < 0 || lo < 0 || (hi == 0 && lo == 0)) {
                cosim_release(c, out);
                return cosim_fail(c, "%s: resource location %s has a bad %%-escape", fn, uri),
                       NULL;
            }
            *o++ = (char)(hi * 16 + lo);
            s += 2;
        } else {
            *o++ = *s;
        }
    }
    *o = '\0';
    return out;
}

static int read_values(Instance *c, const char *fn, FILE *f, const char *path) {
    size_t nd = (size_t)CFG->n_data, k;
    double *d = c->p + CFG->np;
    unsigned char head[16], b[8];
    unsigned long long count = 0, h = COSIM_HASH_START, bits;
    int i;
    if (fread(head, 1, sizeof head, f) != sizeof head || memcmp(head, COSIM_DATA_MAGIC, 8) != 0)
        return cosim_fail(c, "%s: %s is not a cosim data file (no " COSIM_DATA_MAGIC
                             " header)", fn, path);
    for (i = 7; i >= 0; i--) count = (count << 8) | head[8 + i];
    if (count != (unsigned long long)nd)
        return cosim_fail(c, "%s: %s holds %llu values, this FMU needs %zu", fn, path, count, nd);
    for (k = 0; k < nd; k++) {
        if (fread(b, 1, sizeof b, f) != sizeof b)
            return cosim_fail(c, "%s: %s is truncated: %zu of its %zu values", fn, path, k, nd);
        h = cosim_hash(h, b, sizeof b);
        for (bits = 0, i = 7; i >= 0; i--) bits = (bits << 8) | b[i]; /* little-endian */
        memcpy(&d[k], &bits, sizeof bits);
    }
    if (fgetc(f) != EOF) return cosim_fail(c, "%s: %s has bytes after its values", fn, path);
    if (h != CFG->data_hash)
        return cosim_fail(c, "%s: %s is not the data this FMU was built with (checksum)", fn,
                          path);
    return COSIM_OK;
}

int cosim_load_data(Instance *c, const char *fn, const char *resources, int is_uri) {
    const char *base, *name = CFG->data_resource;
    char *dir = NULL, *path;
    size_t len;
    FILE *f;
    int status;
    if (CFG->n_data <= 0) return COSIM_OK;
    if (!resources || !*resources)
        return cosim_fail(c, "%s: %s reads resources/%s, but the resource location is %s", fn,
                          CFG->model_identifier, name, resources ? "empty" : "NULL");
    if (is_uri && !(dir = uri_path(c, fn, resources))) return COSIM_ERROR;
    base = dir ? dir : resources;
    len = strlen(base);
    path = (char *)cosim_allocate(c, len + strlen(name) + 2, 1);
    if (!path) {
        cosim_release(c, dir);
        return cosim_fail(c, "%s: out of memory", fn);
    }
    strcpy(path, base);
    if (len && base[len - 1] != '/' && base[len - 1] != '\\') strcat(path, "/");
    strcat(path, name);
    cosim_release(c, dir);
    f = fopen(path, "rb");
    if (!f) {
        status = cosim_fail(c, "%s: cannot open the data file %s", fn, path);
    } else {
        status = read_values(c, fn, f, path);
        fclose(f);
    }
    cosim_release(c, path);
    return status;
}
