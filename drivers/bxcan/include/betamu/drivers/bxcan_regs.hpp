// The STM32F4 bxCAN register block (RM0090 rev 19, section 32.9 "bxCAN
// registers"): one struct of volatile 32-bit registers laid out at the
// peripheral's base address (CAN1 0x40006400, CAN2 0x40006800), and the bit
// fields the driver uses. Offsets are checked against the reference manual's
// register map (table 184) below.
#pragma once

#include <cstddef>
#include <cstdint>

namespace betamu::drivers::bxcan {

/// Transmit mailbox (CAN_TIxR, CAN_TDTxR, CAN_TDLxR, CAN_TDHxR).
struct TxMailbox {
  volatile std::uint32_t TIR;   ///< identifier, IDE, RTR, TXRQ
  volatile std::uint32_t TDTR;  ///< DLC, TGT, time stamp
  volatile std::uint32_t TDLR;  ///< data bytes 0..3 (byte 0 in bits 7:0)
  volatile std::uint32_t TDHR;  ///< data bytes 4..7
};

/// Receive FIFO output mailbox (CAN_RIxR, CAN_RDTxR, CAN_RDLxR, CAN_RDHxR).
struct RxMailbox {
  volatile std::uint32_t RIR;   ///< identifier, IDE, RTR
  volatile std::uint32_t RDTR;  ///< DLC, filter match index, time stamp
  volatile std::uint32_t RDLR;  ///< data bytes 0..3
  volatile std::uint32_t RDHR;  ///< data bytes 4..7
};

/// Filter bank (CAN_FiR1, CAN_FiR2).
struct FilterBank {
  volatile std::uint32_t FR1;
  volatile std::uint32_t FR2;
};

/// The whole register block of one bxCAN (CAN1; CAN2 shares CAN1's filters).
struct Registers {
  volatile std::uint32_t MCR;    ///< 0x000 master control
  volatile std::uint32_t MSR;    ///< 0x004 master status
  volatile std::uint32_t TSR;    ///< 0x008 transmit status
  volatile std::uint32_t RF0R;   ///< 0x00C receive FIFO 0
  volatile std::uint32_t RF1R;   ///< 0x010 receive FIFO 1
  volatile std::uint32_t IER;    ///< 0x014 interrupt enable
  volatile std::uint32_t ESR;    ///< 0x018 error status
  volatile std::uint32_t BTR;    ///< 0x01C bit timing
  std::uint32_t reserved0[88];   ///< 0x020..0x17F
  TxMailbox tx[3];               ///< 0x180..0x1AF
  RxMailbox rx[2];               ///< 0x1B0..0x1CF
  std::uint32_t reserved1[12];   ///< 0x1D0..0x1FF
  volatile std::uint32_t FMR;    ///< 0x200 filter master
  volatile std::uint32_t FM1R;   ///< 0x204 filter mode (0 mask, 1 list)
  std::uint32_t reserved2;       ///< 0x208
  volatile std::uint32_t FS1R;   ///< 0x20C filter scale (0 dual 16-bit, 1 single 32-bit)
  std::uint32_t reserved3;       ///< 0x210
  volatile std::uint32_t FFA1R;  ///< 0x214 filter FIFO assignment (0 FIFO0, 1 FIFO1)
  std::uint32_t reserved4;       ///< 0x218
  volatile std::uint32_t FA1R;   ///< 0x21C filter activation
  std::uint32_t reserved5[8];    ///< 0x220..0x23F
  FilterBank filter[28];         ///< 0x240..0x31F
};

static_assert(offsetof(Registers, MSR) == 0x004);
static_assert(offsetof(Registers, ESR) == 0x018);
static_assert(offsetof(Registers, BTR) == 0x01C);
static_assert(offsetof(Registers, tx) == 0x180);
static_assert(offsetof(Registers, rx) == 0x1B0);
static_assert(offsetof(Registers, FMR) == 0x200);
static_assert(offsetof(Registers, FS1R) == 0x20C);
static_assert(offsetof(Registers, FFA1R) == 0x214);
static_assert(offsetof(Registers, FA1R) == 0x21C);
static_assert(offsetof(Registers, filter) == 0x240);
static_assert(sizeof(Registers) == 0x320);

inline constexpr std::uintptr_t kCan1Base = 0x40006400u;
inline constexpr std::uintptr_t kCan2Base = 0x40006800u;
inline constexpr std::uint32_t kFilterBanks = 28;       ///< banks shared by CAN1 and CAN2
inline constexpr std::uint32_t kCan1FilterBanks = 14;   ///< CAN2SB reset value: banks 0..13 are CAN1's

// CAN_MCR (reset 0x0001'0002: SLEEP and DBF set)
inline constexpr std::uint32_t kMcrInrq = 1u << 0;   ///< initialization request
inline constexpr std::uint32_t kMcrSleep = 1u << 1;  ///< sleep mode request
inline constexpr std::uint32_t kMcrTxfp = 1u << 2;   ///< TX FIFO priority: chronological order
inline constexpr std::uint32_t kMcrRflm = 1u << 3;   ///< RX FIFO locked mode
inline constexpr std::uint32_t kMcrNart = 1u << 4;   ///< no automatic retransmission
inline constexpr std::uint32_t kMcrAwum = 1u << 5;   ///< automatic wake-up
inline constexpr std::uint32_t kMcrAbom = 1u << 6;   ///< automatic bus-off management
inline constexpr std::uint32_t kMcrTtcm = 1u << 7;   ///< time triggered communication
inline constexpr std::uint32_t kMcrReset = 1u << 15; ///< software master reset
inline constexpr std::uint32_t kMcrDbf = 1u << 16;   ///< debug freeze
inline constexpr std::uint32_t kMcrResetValue = 0x00010002u;

// CAN_MSR (reset 0x0000'0C02: SLAK, SAMP, RX)
inline constexpr std::uint32_t kMsrInak = 1u << 0;   ///< initialization acknowledge
inline constexpr std::uint32_t kMsrSlak = 1u << 1;   ///< sleep acknowledge
inline constexpr std::uint32_t kMsrErri = 1u << 2;   ///< error interrupt (rc_w1)
inline constexpr std::uint32_t kMsrWkui = 1u << 3;   ///< wake-up interrupt (rc_w1)
inline constexpr std::uint32_t kMsrSlaki = 1u << 4;  ///< sleep acknowledge interrupt (rc_w1)
inline constexpr std::uint32_t kMsrResetValue = 0x00000C02u;

// CAN_TSR (reset 0x1C00'0000: all three mailboxes empty)
constexpr std::uint32_t tsr_rqcp(std::uint32_t mb) { return 1u << (8u * mb); }       ///< request completed (rc_w1)
constexpr std::uint32_t tsr_txok(std::uint32_t mb) { return 1u << (8u * mb + 1u); }  ///< transmission OK
constexpr std::uint32_t tsr_alst(std::uint32_t mb) { return 1u << (8u * mb + 2u); }  ///< arbitration lost
constexpr std::uint32_t tsr_terr(std::uint32_t mb) { return 1u << (8u * mb + 3u); }  ///< transmission error
constexpr std::uint32_t tsr_abrq(std::uint32_t mb) { return 1u << (8u * mb + 7u); }  ///< abort request (rs)
constexpr std::uint32_t tsr_tme(std::uint32_t mb) { return 1u << (26u + mb); }       ///< mailbox empty
inline constexpr std::uint32_t kTsrCodeShift = 24;   ///< CODE[1:0]: number of the next empty mailbox
inline constexpr std::uint32_t kTsrTmeAll = 7u << 26;
inline constexpr std::uint32_t kTsrResetValue = 0x1C000000u;

// CAN_RFxR
inline constexpr std::uint32_t kRfFmpMask = 3u;      ///< FMP[1:0]: messages pending (0..3)
inline constexpr std::uint32_t kRfFull = 1u << 3;    ///< FIFO full (rc_w1)
inline constexpr std::uint32_t kRfFovr = 1u << 4;    ///< FIFO overrun (rc_w1)
inline constexpr std::uint32_t kRfRfom = 1u << 5;    ///< release output mailbox (rs)

// CAN_IER
inline constexpr std::uint32_t kIerTmeie = 1u << 0;
inline constexpr std::uint32_t kIerFmpie0 = 1u << 1;
inline constexpr std::uint32_t kIerFfie0 = 1u << 2;
inline constexpr std::uint32_t kIerFovie0 = 1u << 3;
inline constexpr std::uint32_t kIerFmpie1 = 1u << 4;
inline constexpr std::uint32_t kIerFfie1 = 1u << 5;
inline constexpr std::uint32_t kIerFovie1 = 1u << 6;
inline constexpr std::uint32_t kIerEwgie = 1u << 8;
inline constexpr std::uint32_t kIerEpvie = 1u << 9;
inline constexpr std::uint32_t kIerBofie = 1u << 10;
inline constexpr std::uint32_t kIerLecie = 1u << 11;
inline constexpr std::uint32_t kIerErrie = 1u << 15;

// CAN_ESR
inline constexpr std::uint32_t kEsrEwgf = 1u << 0;   ///< error warning flag (TEC or REC >= 96)
inline constexpr std::uint32_t kEsrEpvf = 1u << 1;   ///< error passive flag (TEC or REC > 127)
inline constexpr std::uint32_t kEsrBoff = 1u << 2;   ///< bus-off flag
inline constexpr std::uint32_t kEsrLecShift = 4;     ///< LEC[2:0]: last error code
inline constexpr std::uint32_t kEsrLecMask = 7u << 4;
inline constexpr std::uint32_t kEsrTecShift = 16;    ///< TEC[7:0]
inline constexpr std::uint32_t kEsrRecShift = 24;    ///< REC[7:0]

// CAN_BTR
inline constexpr std::uint32_t kBtrBrpMask = 0x3FFu;  ///< BRP[9:0]: prescaler - 1
inline constexpr std::uint32_t kBtrTs1Shift = 16;     ///< TS1[3:0]: BS1 - 1
inline constexpr std::uint32_t kBtrTs2Shift = 20;     ///< TS2[2:0]: BS2 - 1
inline constexpr std::uint32_t kBtrSjwShift = 24;     ///< SJW[1:0]: SJW - 1
inline constexpr std::uint32_t kBtrLbkm = 1u << 30;   ///< loop back mode
inline constexpr std::uint32_t kBtrSilm = 1u << 31;   ///< silent mode
inline constexpr std::uint32_t kBtrResetValue = 0x01230000u;

// CAN_TIxR / CAN_RIxR
inline constexpr std::uint32_t kIrTxrq = 1u << 0;     ///< transmit request (TIR only)
inline constexpr std::uint32_t kIrRtr = 1u << 1;      ///< remote frame
inline constexpr std::uint32_t kIrIde = 1u << 2;      ///< extended identifier
inline constexpr std::uint32_t kIrStidShift = 21;     ///< STID[10:0]
inline constexpr std::uint32_t kIrExidShift = 3;      ///< EXID[28:0]
// CAN_TDTxR / CAN_RDTxR
inline constexpr std::uint32_t kDtDlcMask = 0xFu;
inline constexpr std::uint32_t kDtFmiShift = 8;       ///< FMI[7:0] (RDTR only)

// CAN_FMR (reset 0x2A1C'0E01: FINIT set, CAN2SB = 14)
inline constexpr std::uint32_t kFmrFinit = 1u << 0;   ///< filter init mode
inline constexpr std::uint32_t kFmrCan2sbShift = 8;   ///< CAN2SB[5:0]
inline constexpr std::uint32_t kFmrResetValue = 0x2A1C0E01u;

// Filter register formats (RM0090 figure 342).
/// 16-bit filter: STID[10:0] in bits 15:5, RTR bit 4, IDE bit 3, EXID[17:15] bits 2:0.
constexpr std::uint32_t filter16_std(std::uint32_t id) { return (id & 0x7FFu) << 5; }
inline constexpr std::uint32_t kFilter16Rtr = 1u << 4;
inline constexpr std::uint32_t kFilter16Ide = 1u << 3;
/// 32-bit filter: the CAN_RIxR layout (STID/EXID, IDE bit 2, RTR bit 1).
constexpr std::uint32_t filter32_std(std::uint32_t id) { return (id & 0x7FFu) << kIrStidShift; }
constexpr std::uint32_t filter32_ext(std::uint32_t id) { return ((id & 0x1FFFFFFFu) << kIrExidShift) | kIrIde; }

}  // namespace betamu::drivers::bxcan
