/* Messages of the status codes. */
#include "tsg_status.h"

const char *tsg_strerror(tsg_status status)
{
    switch (status) {
    case TSG_OK: return "success";
    case TSG_ENOCONV: return "did not converge";
    case TSG_ESINGULAR: return "singular system";
    case TSG_EDOMAIN: return "configuration outside the model's domain";
    case TSG_EINVAL: return "invalid argument";
    case TSG_ENOMEM: return "out of memory";
    case TSG_EPARSE: return "invalid problem file";
    case TSG_EIO: return "input/output error";
    case TSG_EBACKEND: return "solver backend not built in";
    }
    return "unknown status";
}
