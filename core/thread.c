#include "core/core.h"

#include <pthread.h>
#include <stdatomic.h>
#include <time.h>
#include <unistd.h>

static double _clock_seconds(clockid_t clock)
{
    struct timespec ts;
    clock_gettime(clock, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

double sy_time_now(void) { return _clock_seconds(CLOCK_MONOTONIC); }

double sy_cpu_time_now(void) { return _clock_seconds(CLOCK_PROCESS_CPUTIME_ID); }

double sy_thread_cpu_time_now(void) { return _clock_seconds(CLOCK_THREAD_CPUTIME_ID); }

int sy_cpu_count(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : (n > 256 ? 256 : (int)n);
}

typedef struct {
    size_t n, grain;
    atomic_size_t next;
    sy_range_fn fn;
    void *user;
} _sy_pfor;

typedef struct {
    _sy_pfor *job;
    int thread;
} _sy_pfor_worker;

static void _sy_pfor_run(_sy_pfor *job, int thread)
{
    for (;;) {
        size_t begin = atomic_fetch_add(&job->next, job->grain);
        if (begin >= job->n) break;
        size_t end = begin + job->grain < job->n ? begin + job->grain : job->n;
        job->fn(begin, end, thread, job->user);
    }
}

static void *_sy_pfor_main(void *arg)
{
    _sy_pfor_worker *w = arg;
    _sy_pfor_run(w->job, w->thread);
    return NULL;
}

void sy_parallel_for(size_t n, size_t grain, int threads, sy_range_fn fn, void *user)
{
    if (n == 0) return;
    if (grain == 0) grain = 1;
    if (threads <= 0) threads = sy_cpu_count();
    size_t chunks = (n + grain - 1) / grain;
    if ((size_t)threads > chunks) threads = (int)chunks;
    if (threads > 64) threads = 64;
    _sy_pfor job = {.n = n, .grain = grain, .fn = fn, .user = user};
    atomic_init(&job.next, 0);
    pthread_t tid[64];
    _sy_pfor_worker workers[64];
    int started = 0;
    for (int t = 1; t < threads; t++) {
        workers[t] = (_sy_pfor_worker){&job, t};
        if (pthread_create(&tid[t], NULL, _sy_pfor_main, &workers[t]) != 0) break;
        started = t;
    }
    _sy_pfor_run(&job, 0); /* the caller works too; if no thread started it does all */
    for (int t = 1; t <= started; t++) pthread_join(tid[t], NULL);
}
