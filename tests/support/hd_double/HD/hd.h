#pragma once
// Test double of the OpenHaptics HD API: exactly the declarations client/device/
// openhaptics_device.cc uses, with the SDK's names and signatures as its reference documents them
// (OpenHaptics Toolkit 3.x, hd.h / hdDefines.h; the numeric values of the constants are the
// double's own), so that file compiles here unchanged and its unit test runs without the SDK or a
// device. The fake (hd_double.cc) runs the
// scheduled callbacks from a scheduler thread of its own at 1 kHz; hd_double_control.h is the
// test's side (the device's pose, the forces it got, the calls made outside a frame).
//
// Not the SDK: nothing here says how the real one behaves beyond the call sequence.

#ifdef __cplusplus
extern "C" {
#endif

typedef unsigned int HHD;
typedef unsigned int HDenum;
typedef unsigned int HDErrorCode;
typedef unsigned int HDCallbackCode;
typedef unsigned long HDSchedulerHandle;
typedef unsigned short HDushort;
typedef int HDint;
typedef double HDdouble;
typedef const char* HDstring;

#define HDCALLBACK
typedef HDCallbackCode(HDCALLBACK* HDSchedulerCallback)(void* pUserData);

typedef struct {
  HDErrorCode errorCode;
  int internalErrorCode;
  HHD hHD;
} HDErrorInfo;

#define HD_SUCCESS 0x0000
#define HD_DEVICE_ERROR(X) (((X).errorCode) != HD_SUCCESS)
#define HD_INVALID_HANDLE 0xFFFFFFFF
#define HD_DEFAULT_DEVICE NULL

#define HD_CALLBACK_DONE 0
#define HD_CALLBACK_CONTINUE 1
#define HD_MAX_SCHEDULER_PRIORITY 0xffff

// Parameters (hdGet* / hdSet*) and capabilities (hdEnable).
#define HD_CURRENT_BUTTONS 0x2000
#define HD_CURRENT_POSITION 0x2050
#define HD_CURRENT_VELOCITY 0x2051
#define HD_CURRENT_FORCE 0x2700
#define HD_NOMINAL_MAX_FORCE 0x2603
#define HD_NOMINAL_MAX_CONTINUOUS_FORCE 0x2604
#define HD_USABLE_WORKSPACE_DIMENSIONS 0x2551
#define HD_FORCE_OUTPUT 0x4000

HHD hdInitDevice(HDstring pConfigName);
void hdMakeCurrentDevice(HHD hHD);
void hdDisableDevice(HHD hHD);
void hdEnable(HDenum cap);
HDErrorInfo hdGetError(void);
HDstring hdGetErrorString(HDErrorCode errorCode);

void hdBeginFrame(HHD hHD);
void hdEndFrame(HHD hHD);
void hdGetDoublev(HDenum pname, HDdouble* params);
void hdGetIntegerv(HDenum pname, HDint* params);
void hdSetDoublev(HDenum pname, const HDdouble* params);

HDSchedulerHandle hdScheduleAsynchronous(HDSchedulerCallback pCallback, void* pUserData,
                                         HDushort nPriority);
void hdUnschedule(HDSchedulerHandle hHandle);
void hdStartScheduler(void);
void hdStopScheduler(void);

#ifdef __cplusplus
}
#endif
