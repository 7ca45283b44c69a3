/* FMU state of the generic wrapper (core, shared by FMI 2.0 and 3.0): get/set/free and
 * (de)serialisation.
 *
 * A snapshot is the machine state, interface type, t, x_stale and the doubles x, u, p.
 * Serialised, it is those bytes as they are (native byte order), headed by a magic
 * number, a hash of the guid (a state of another FMU or another build is refused), the
 * count of doubles and an FNV-1a checksum of everything else (truncated or corrupted
 * bytes are refused). Every state is validated, field by field, before it is used.
 */
#include "cosim_instance.h" /* first: it sets up the C library (MinGW) */

#include <math.h>
#include <string.h>


#define SNAPSHOT_MAGIC 0x434f53494d465332ULL /* "COSIMFS2" */

typedef struct {
    unsigned long long magic, guid_hash, count, checksum;
    int machine_state, fmu_type, x_stale, reserved;
    double t;
    double values[]; /* x, u, p */
} Snapshot;

static size_t snapshot_count(void) {
    return (size_t)CFG->nx + (size_t)CFG->nu + (size_t)CFG->np;
}

static size_t snapshot_bytes(void) {
    return sizeof(Snapshot) + sizeof(double) * snapshot_count();
}

static unsigned long long guid_hash(void) {
    return cosim_hash(COSIM_HASH_START, CFG->guid, strlen(CFG->guid));
}

/* Checksum of the whole snapshot with the checksum field taken as zero. */
static unsigned long long checksum(const Snapshot *s) {
    const unsigned char *b = (const unsigned char *)s;
    const size_t at = offsetof(Snapshot, checksum), end = at + sizeof s->checksum;
    const unsigned long long zero = 0;
    unsigned long long h = cosim_hash(COSIM_HASH_START, b, at);
    h = cosim_hash(h, &zero, sizeof zero);
    return cosim_hash(h, b + end, snapshot_bytes() - end);
}

/* Only the header: enough to know the memory is a whole snapshot of this FMU. */
static const char *header_problem(const Snapshot *s) {
    if (!s) return "NULL state";
    if (s->magic != SNAPSHOT_MAGIC) return "not an FMU state of a cosim FMU";
    if (s->guid_hash != guid_hash()) return "the state belongs to another FMU (guid differs)";
    if (s->count != snapshot_count()) return "the state has the wrong number of values";
    return NULL;
}

/* Why the snapshot cannot be set on instance c, or NULL. */
static const char *snapshot_problem(const Instance *c, const Snapshot *s) {
    const int cs_states = S_INSTANTIATED | S_INIT | S_STEP_COMPLETE | S_TERMINATED | S_ERROR;
    const int me_states = S_INSTANTIATED | S_INIT | S_EVENT | S_CONTINUOUS | S_TERMINATED |
                          S_ERROR;
    const char *bad = header_problem(s);
    size_t k;
    int ms;
    if (bad) return bad;
    if (s->checksum != checksum(s)) return "the state is corrupted (checksum differs)";
    if (s->fmu_type != c->type)
        return c->type == COSIM_CS ? "the state is of a Model Exchange instance"
                                           : "the state is of a Co-Simulation instance";
    ms = s->machine_state;
    if (ms <= 0 || (ms & (ms - 1)) != 0 ||
        !(ms & (c->type == COSIM_CS ? cs_states : me_states)))
        return "the state has an invalid machine state";
    if ((s->x_stale != 0 && s->x_stale != 1) || !isfinite(s->t))
        return "the state has invalid time or flags";
    for (k = 0; k < snapshot_count(); k++)
        if (!isfinite(s->values[k])) return "the state has a non-finite value";
    return NULL;
}

static void take_snapshot(const Instance *c, Snapshot *s) {
    double *v = s->values;
    memset(s, 0, sizeof(Snapshot));
    s->magic = SNAPSHOT_MAGIC;
    s->guid_hash = guid_hash();
    s->count = snapshot_count();
    s->machine_state = c->state;
    s->fmu_type = c->type;
    s->x_stale = c->x_stale;
    s->t = c->t;
    memcpy(v, c->x, sizeof(double) * (size_t)CFG->nx);
    memcpy(v + CFG->nx, c->u, sizeof(double) * (size_t)CFG->nu);
    memcpy(v + CFG->nx + CFG->nu, c->p, sizeof(double) * (size_t)CFG->np);
    s->checksum = checksum(s);
}

int cosim_get_state(Instance *c, const char *fn, void **state) {
    const char *bad;
    if (!state) return cosim_fail(c, "%s: NULL argument", fn);
    if (*state && (bad = header_problem((const Snapshot *)*state)))
        return cosim_fail(c, "%s: the state to overwrite: %s", fn, bad);
    if (!*state) *state = cosim_allocate(c, 1, snapshot_bytes());
    if (!*state) return cosim_fail(c, "%s: out of memory", fn);
    take_snapshot(c, (Snapshot *)*state);
    return COSIM_OK;
}

int cosim_set_state(Instance *c, const char *fn, const void *state) {
    const Snapshot *s = (const Snapshot *)state;
    const char *bad;
    if ((bad = snapshot_problem(c, s))) return cosim_fail(c, "%s: %s", fn, bad);
    c->state = s->machine_state;
    c->t = s->t;
    c->x_stale = s->x_stale;
    memcpy(c->x, s->values, sizeof(double) * (size_t)CFG->nx);
    memcpy(c->u, s->values + CFG->nx, sizeof(double) * (size_t)CFG->nu);
    memcpy(c->p, s->values + CFG->nx + CFG->nu, sizeof(double) * (size_t)CFG->np);
    memcpy(c->x_start, c->x, sizeof(double) * (size_t)CFG->nx);
    c->y_valid = c->xdot_valid = 0;
    return COSIM_OK;
}

int cosim_free_state(Instance *c, const char *fn, void **state) {
    const char *bad;
    if (!state) return cosim_fail(c, "%s: NULL argument", fn);
    if (!*state) return COSIM_OK;
    if ((bad = header_problem((const Snapshot *)*state))) /* not ours: do not free it */
        return cosim_fail(c, "%s: %s", fn, bad);
    ((Snapshot *)*state)->magic = 0; /* a stale pointer set later is refused */
    cosim_release(c, *state);
    *state = NULL;
    return COSIM_OK;
}

int cosim_state_size(Instance *c, const char *fn, const void *state, size_t *size) {
    const char *bad;
    if (!size) return cosim_fail(c, "%s: NULL size", fn);
    if ((bad = header_problem((const Snapshot *)state))) return cosim_fail(c, "%s: %s", fn, bad);
    *size = snapshot_bytes();
    return COSIM_OK;
}

int cosim_serialize_state(Instance *c, const char *fn, const void *state,
                          unsigned char bytes[], size_t size) {
    const char *bad;
    if ((bad = header_problem((const Snapshot *)state))) return cosim_fail(c, "%s: %s", fn, bad);
    if (!bytes || size < snapshot_bytes())
        return cosim_fail(c, "%s: needs a buffer of %zu bytes, got %zu%s", fn,
                          snapshot_bytes(), size, bytes ? "" : " (NULL)");
    memcpy(bytes, state, snapshot_bytes());
    return COSIM_OK;
}

/* The bytes are copied into new memory (aligned) and validated there. */
int cosim_deserialize_state(Instance *c, const char *fn, const unsigned char bytes[],
                            size_t size, void **state) {
    const char *bad;
    Snapshot *s;
    if (!bytes || !state) return cosim_fail(c, "%s: NULL argument", fn);
    if (size != snapshot_bytes())
        return cosim_fail(c, "%s: expected %zu bytes, got %zu", fn, snapshot_bytes(), size);
    if (*state && (bad = header_problem((const Snapshot *)*state)))
        return cosim_fail(c, "%s: the state to overwrite: %s", fn, bad);
    s = (Snapshot *)cosim_allocate(c, 1, snapshot_bytes());
    if (!s) return cosim_fail(c, "%s: out of memory", fn);
    memcpy(s, bytes, snapshot_bytes());
    if ((bad = snapshot_problem(c, s))) {
        cosim_release(c, s);
        return cosim_fail(c, "%s: the bytes are refused: %s", fn, bad);
    }
    if (*state) { /* overwrite the state given, as GetFMUstate does */
        memcpy(*state, s, snapshot_bytes());
        cosim_release(c, s);
    } else {
        *state = s;
    }
    return COSIM_OK;
}
