/* cmd_diff.c - `ropetrace diff A B`: the paper's Table 3 statistics between two images. */
#include "rt_cli.h"
#include "rt_render_cli.h"
#include "core/rt_metrics.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { OPT_JSON = RT_OPT_FIRST_LOCAL };

void rt_help_diff(FILE *out)
{
    fprintf(out,
            "usage: ropetrace diff A B [--json]\n\n"
            "Compares two images as 8-bit sRGB RGB (PNG or any format OpenImageIO reads; EXR\n"
            "through the same tone map as `render` writes PNG with). Per pixel and channel\n"
            "|A - B| in %% of 255: mean, std (population), mean+2std, min, max (the paper's\n"
            "Table 3); rmse (%% of 255) and psnr (dB) as oiiotool --diff computes them on 8-bit\n"
            "values (oiiotool's mean, RMS and max are these / 100); and the share of pixels in\n"
            "which any channel differs by more than 1, 5 and 20 %% of 255.\n\n"
            "options:\n"
            "  --json            one JSON object: mean, std, mean_plus_2std, min, max, rmse,\n"
            "                    psnr (null for identical images), over_1, over_5, over_20,\n"
            "                    width, height and the run record\n" RT_CLI_COMMON_HELP);
}

int rt_cmd_diff(int argc, char **argv)
{
    static const struct option opts[] = {RT_CLI_COMMON_OPTIONS, {"json", no_argument, 0, OPT_JSON},
                                         {0, 0, 0, 0}};
    rt_cli_opts o;
    rt_cli_opts_init(&o, "diff");
    int json = 0, c;
    while ((c = rt_cli_next_option(&o, argc, argv, ":h", opts)) != -1) {
        if (c != OPT_JSON)
            return RT_EXIT_USAGE; /* RT_OPT_BAD */
        json = 1;
    }
    if (o.help) {
        rt_help_diff(stdout);
        return RT_EXIT_OK;
    }
    if (argc - optind != 2)
        return rt_cli_usage("diff", "needs exactly two images, got %d", argc - optind);
    rt_set_quiet(o.quiet);
    const char *pa = argv[optind], *pb = argv[optind + 1];
    uint8_t *a = NULL, *b = NULL;
    int wa, ha, wb, hb;
    rt_status st = rt_cli_read_rgb8(pa, &a, &wa, &ha);
    if (st == RT_OK)
        st = rt_cli_read_rgb8(pb, &b, &wb, &hb);
    if (st == RT_OK && (wa != wb || ha != hb))
        st = rt_fail(RT_ERR_INPUT, "%s: %dx%d, but %s is %dx%d", pb, wb, hb, pa, wa, ha);
    rt_image_stats s;
    if (st == RT_OK)
        st = rt_metrics_compare_u8(a, b, (uint32_t)wa, (uint32_t)ha, 3, &s);
    free(a);
    free(b);
    if (st != RT_OK)
        return rt_cli_fail(st);

    if (!json) {
        printf("%s vs %s: %dx%d, |delta| of 8-bit sRGB channels in %% of 255\n", pa, pb, wa, ha);
        printf("  mean       %10.4f\n  std        %10.4f\n  mean+2std  %10.4f\n", s.mean, s.std,
               s.mean_plus_2std);
        printf("  min        %10.4f\n  max        %10.4f\n  rmse       %10.4f\n", s.min, s.max,
               s.rmse);
        printf("  psnr       %10.4f dB\n", s.psnr);
        printf("  over 1%%    %10.4f %% of pixels\n  over 5%%    %10.4f %% of pixels\n"
               "  over 20%%   %10.4f %% of pixels\n",
               s.over_1, s.over_5, s.over_20);
        return RT_EXIT_OK;
    }
    rt_json cfg = {0}, j = {0};
    rt_json_printf(&cfg, "{\"a\": ");
    rt_json_string(&cfg, pa);
    rt_json_printf(&cfg, ", \"b\": ");
    rt_json_string(&cfg, pb);
    rt_json_printf(&cfg, "}");
    rt_json_printf(&j, "{\"width\": %d, \"height\": %d, \"mean\": %.17g, \"std\": %.17g, "
                       "\"mean_plus_2std\": %.17g, \"min\": %.17g, \"max\": %.17g, "
                       "\"rmse\": %.17g, ",
                   wa, ha, s.mean, s.std, s.mean_plus_2std, s.min, s.max, s.rmse);
    if (isfinite(s.psnr))
        rt_json_printf(&j, "\"psnr\": %.17g, ", s.psnr);
    else
        rt_json_printf(&j, "\"psnr\": null, ");
    rt_json_printf(&j, "\"over_1\": %.17g, \"over_5\": %.17g, \"over_20\": %.17g, ", s.over_1,
                   s.over_5, s.over_20);
    rt_json_run_record(&j, "diff", 1, &cfg);
    rt_json_printf(&j, "}\n");
    int rc = RT_EXIT_OK;
    if (j.oom) {
        rc = rt_cli_fail(rt_fail(RT_ERR_RUNTIME, "diff: out of memory for the JSON output"));
    } else {
        fputs(j.buf, stdout);
    }
    rt_json_free(&cfg);
    rt_json_free(&j);
    return rc;
}
