/* sylva: terrain-scale vegetation. One program, git-style subcommands. */
#include "cli.h"

#include <stdio.h>
#include <string.h>
#include <unistd.h>

static const char *_usage =
    "usage: sylva <command> [options]\n"
    "\n"
    "commands:\n"
    "  explore   open a window and fly over the scene\n"
    "            W/A/S/D move, E/Q up/down, Shift faster, wheel sets speed,\n"
    "            right mouse drag looks, F2 wireframe, Esc quits\n"
    "            [--width W --height H] [--camera X,Y,Z,YAW,PITCH]\n"
    "            [--frames N] [--screenshot F.png]   (stop after N frames)\n"
    "            [--instances F.svi|F.csv] [--target-ms N] (hold frames near N ms by\n"
    "            moving plant LOD and terrain error; default 50 on a software\n"
    "            rasteriser, 0 turns it off) [--tour] (fly the circle bench flies, on\n"
    "            and on, at the speed the wheel sets)\n"
    "  render    draw the scene headless into a PNG\n"
    "            [--out F.png] (default forest.png) [--width W --height H]\n"
    "            [--camera X,Y,Z,YAW,PITCH] [--lod auto|full] [--time SECONDS]\n"
    "            [--instances F.svi|F.csv] (plants from a file instead of placing them)\n"
    "            [--backend egl|osmesa] (default: EGL when it works, else OSMesa)\n"
    "            [--species NAME]: one plant (a species of the scene, or builtin:pine,\n"
    "            builtin:broadleaf, builtin:shrub, builtin:grass) from four sides at\n"
    "            LOD0 over LOD1, with its triangle counts (default out: species.png)\n"
    "  bench     fly a fixed circle over the scene headless and time every frame\n"
    "            [--frames N] (120) [--width W --height H] [--json F.json]\n"
    "            [--mode sylva|instanced|naive] (culled LOD and impostors | every plant\n"
    "            at LOD0 instanced | one draw call per plant) [--instances F]\n"
    "            [--compare] (sylva, instanced, naive and bare terrain in one run,\n"
    "            with the ratios; sylva and bare frame by frame side by side, then\n"
    "            the slow baselines, which fly a few frames)\n"
    "            [--target-ms N] (settle plant LOD and terrain error to N ms)\n"
    "            [--png-every K] (keep frames 1, K+1, ... as bench-MODE-NNNN.png)\n"
    "            [--camera X,Y,Z,YAW,PITCH] (time that one view, as render draws it,\n"
    "            instead of flying the circle; the wind goes on)\n"
    "            [--sweep trees=N1,N2,...] (worlds of that many trees and shrubs at the\n"
    "            scene's density: how frame, selection and memory grow with the world)\n"
    "            [--backend egl|osmesa] (default: EGL when it works, else OSMesa)\n"
    "  scatter   place the scene's trees and shrubs, with timings per stage\n"
    "            --out F.csv|F.svi and/or --map F.png [--width W --height H] (map size)\n"
    "            [--instances F.svi|F.csv] (load instead of placing: convert)\n"
    "  wind      the wind at one point, one CSV row per 1/60 s tick\n"
    "            --ticks N, and --csv F.csv and/or --plot F.png (speed, direction and\n"
    "            the pendulum over time, gust starts marked) [--at X,Z] (default: the centre)\n"
    "            [--species NAME] (whose pendulum; default: the first)\n"
    "            columns: tick,t,phase,speed_global,dir_x,dir_z,speed_local,angle,velocity\n"
    "            e.g. --set wind.pendulum=seed --set wind.volatility=50\n"
    "\n"
    "scene options (every command):\n"
    "  --scene F.ini          scene file (default: the built-in data/default.ini)\n"
    "  --set section.key=V    override one scene setting, e.g. --set terrain.seed=7\n"
    "  --terrain PATH         same as --set terrain.source=PATH (.png .pgm .r16 .asc)\n"
    "  --seed N               same as --set scene.seed=N (placement; terrain and\n"
    "                         wind follow it unless their own seed is set)\n"
    "  --lod-scale X          same as --set scene.lod_scale=X: plant detail against\n"
    "                         cost, 0.05..20 (1: levels by height on screen)\n"
    "  --no-cache             make the generated terrain, the placed plants and every\n"
    "                         bake (LOD1 choices, impostors, the ground's light and\n"
    "                         surface) anew instead of taking them from\n"
    "                         $XDG_CACHE_HOME/sylva (~/.cache/sylva); keep nothing\n"
    "                         (the folder is kept under SYLVA_CACHE_MAX_MB, 1024 MiB\n"
    "                         unless set; 0: no limit; the least recently used go)\n"
    "\n"
    "With no command, sylva opens the explorer when a display is present and\n"
    "otherwise renders the default scene to forest.png.\n"
    "Camera: metres, yaw is the compass bearing of the view (0 north, 90 east),\n"
    "pitch in degrees, up positive. Exit status: 0 ok, 1 runtime failure,\n"
    "2 bad usage or input.\n";

volatile sig_atomic_t cli_graceful, cli_interrupted;

static void _on_signal(int sig)
{
    if (cli_graceful && !cli_interrupted) {
        cli_interrupted = sig;
        return;
    }
    sy_atomic_remove_temporaries();
    static const char msg[] = "sylva: interrupted\n";
    ssize_t w = write(STDERR_FILENO, msg, sizeof msg - 1);
    (void)w;
    _exit(128 + sig);
}

void cli_catch_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = _on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

/* `sylva COMMAND --help`: the command's own part of the usage, then the
 * scene options and notes every command shares. */
static void _command_usage(const char *cmd)
{
    size_t n = strlen(cmd);
    const char *p = strstr(_usage, "\ncommands:\n") + 11;
    while (*p && !(strncmp(p, "  ", 2) == 0 && strncmp(p + 2, cmd, n) == 0 && p[2 + n] == ' ')) p = strchr(p, '\n') + 1;
    const char *end = p;
    /* Its lines: up to the next command's, or the blank line after the last. */
    do end = strchr(end, '\n') + 1;
    while (*end != '\n' && strncmp(end, "   ", 3) == 0);
    printf("usage: sylva %s [options]\n\n%.*s", cmd, (int)(end - p), p);
    fputs(strstr(_usage, "\nscene options"), stdout);
}

double cli_start_time;

int main(int argc, char **argv)
{
    cli_start_time = sy_time_now();
    cli_catch_signals();
    if (argc < 2) {
        if (render_window_available()) return cmd_explore(argc, argv, 1);
        char *args[] = {argv[0], "render", "--out", "forest.png", NULL};
        return cmd_render(4, args, 2);
    }
    const char *cmd = argv[1];
    if (strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0 || strcmp(cmd, "help") == 0) {
        fputs(_usage, stdout);
        return 0;
    }
    if (strcmp(cmd, "--version") == 0) {
        if (argc > 2) {
            fprintf(stderr, "sylva: --version takes no arguments ('%s')\n", argv[2]);
            return 2;
        }
        printf("sylva %s\n", SYLVA_VERSION);
        return 0;
    }
    static const char *const commands[] = {"render", "explore", "wind", "scatter", "bench"};
    for (int a = 2; a < argc; a++)
        if (strcmp(argv[a], "--help") == 0 || strcmp(argv[a], "-h") == 0)
            for (size_t c = 0; c < sizeof commands / sizeof commands[0]; c++)
                if (strcmp(cmd, commands[c]) == 0) {
                    _command_usage(cmd);
                    return 0;
                }
    if (strcmp(cmd, "render") == 0) return cmd_render(argc, argv, 2);
    if (strcmp(cmd, "explore") == 0) return cmd_explore(argc, argv, 2);
    if (strcmp(cmd, "wind") == 0) return cmd_wind(argc, argv, 2);
    if (strcmp(cmd, "scatter") == 0) return cmd_scatter(argc, argv, 2);
    if (strcmp(cmd, "bench") == 0) return cmd_bench(argc, argv, 2);
    fprintf(stderr, "sylva: unknown command '%s' (commands: bench, explore, render, scatter, wind; see sylva --help)\n",
            cmd);
    return 2;
}
