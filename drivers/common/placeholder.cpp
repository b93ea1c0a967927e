// Placeholder so vantage_drivers has a source until the drivers land.
namespace vantage::drivers {
int placeholder() { return 0; }
}
