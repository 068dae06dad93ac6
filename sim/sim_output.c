/* Writers for gripsim's log and CSV files. */
#include "sim_output.h"

#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <string.h>

#include "gripd/candump.h"

static void time_text(char *buf, size_t size, int64_t us)
{
	snprintf(buf, size, "%" PRId64 ".%06" PRId64, us / 1000000, us % 1000000);
}

int sim_output_candump_line(char *buf, size_t size, int64_t epoch_us, const char *ifname,
			    const struct sim_frame *f)
{
	struct canframe c;
	struct candump_line l;
	memset(&c, 0, sizeof(c));
	c.time_us = (uint64_t)(epoch_us + f->t_us);
	c.flags = (uint8_t)(f->error ? CANFRAME_ERROR | CANFRAME_EXTENDED : 0u);
	c.id = f->error ? f->can_id & ~SIM_CAN_ERR_FLAG : f->can_id;
	c.len = f->len;
	memcpy(c.data, f->data, f->len);
	if (candump_line_set(&l, &c, ifname) < 0)
		return -EINVAL;
	return candump_format(&l, buf, size);
}

int sim_output_truth_header(FILE *out)
{
	int n = fprintf(out, "time,t_s,beta_rad,fy11_n,fy12_n,fy21_n,fy22_n,fz11_n,fz12_n,fz21_n,fz22_n,mu,vg_mps,"
			     "yaw_rate_radps,ax_mps2,ay_mps2,x_m,y_m,swa_deg,"
			     "ay_meas_mps2,psi_rad,delta_rad,phi_rad,fx11_n,fx12_n,fx21_n,fx22_n\n");
	return n < 0 ? -EIO : 0;
}

int sim_output_truth_row(FILE *out, int64_t epoch_us, const struct sim_truth_row *r)
{
	char t[32];
	time_text(t, sizeof(t), epoch_us + r->t_us);
	int n = fprintf(out,
			"%s,%.3f,%.7f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.4f,%.5f,"
			"%.6f,%.5f,%.5f,%.4f,%.4f,%.3f,"
			"%.5f,%.6f,%.7f,%.7f,%.2f,%.2f,%.2f,%.2f\n",
			t, (double)r->t_us * 1e-6, r->beta_rad, r->fy_n[0], r->fy_n[1], r->fy_n[2], r->fy_n[3],
			r->fz_n[0], r->fz_n[1], r->fz_n[2], r->fz_n[3], r->mu, r->vg_mps,
			r->yaw_rate_radps, r->ax_mps2, r->ay_mps2, r->x_m, r->y_m, r->swa_deg,
			r->ay_meas_mps2, r->psi_rad, r->delta_rad, r->phi_rad,
			r->fx_n[0], r->fx_n[1], r->fx_n[2], r->fx_n[3]);
	return n < 0 ? -EIO : 0;
}

int sim_output_sensor_header(FILE *out)
{
	return fprintf(out, "time,can_id,signal,phys,raw,faulted\n") < 0 ? -EIO : 0;
}

int sim_output_sensor_rows(FILE *out, int64_t epoch_us, const struct sim_event *ev)
{
	if (ev->kind != SIM_EV_FRAME || ev->frame.error)
		return 0;
	char t[32];
	time_text(t, sizeof(t), epoch_us + ev->frame.t_us);
	for (int s = 0; s < SIM_SIG_N; s++) {
		if ((int)sim_esp_signal_msg((enum sim_sig)s) != ev->frame.msg)
			continue;
		if (fprintf(out, "%s,0x%03" PRIX32 ",%s,%.6f,%" PRId64 ",%d\n", t, ev->frame.can_id,
			    sim_esp_signal_name((enum sim_sig)s),
			    ev->phys[s], ev->raw[s], ev->faulted ? 1 : 0) < 0)
			return -EIO;
	}
	return 0;
}
