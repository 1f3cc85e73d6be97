"""Radio channel models: path loss, fading, link budget and the SimPy link object."""

from gocfdr_des.channel.bandwidth_profile import BandwidthProfile
from gocfdr_des.channel.block_fading import BlockFadingGains
from gocfdr_des.channel.budget import (
    LinkBudget,
    LinkBudgetPoint,
    noise_power_dbm,
    shannon_rate_bps,
)
from gocfdr_des.channel.fading import NakagamiPowerGain
from gocfdr_des.channel.pathloss import (
    check_model_name,
    free_space_path_loss_db,
    model_names,
    path_loss_db,
    shadow_fading_sigma_db,
)
from gocfdr_des.channel.shared_link import Radio, SharedLink, TransferRecord

__all__ = [
    "BandwidthProfile",
    "BlockFadingGains",
    "LinkBudget",
    "LinkBudgetPoint",
    "NakagamiPowerGain",
    "Radio",
    "SharedLink",
    "TransferRecord",
    "check_model_name",
    "free_space_path_loss_db",
    "model_names",
    "noise_power_dbm",
    "path_loss_db",
    "shadow_fading_sigma_db",
    "shannon_rate_bps",
]
